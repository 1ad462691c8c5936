//! Stable equilibria as local minima of the potential energy.
//!
//! A conservative structure under a dead load λQ is in stable equilibrium where the potential
//! Π(x) = W(x) − λ Qᵀx has a local minimum: r = ∇Π = 0 and the tangent K = ∇²Π positive
//! definite. Newton's method finds any stationary point, stable or not; on a path that passes a
//! limit point or a bifurcation it stays on the unstable branch (or wanders). A slowly loaded
//! real structure instead snaps to a neighbouring minimum. This solver follows that physics:
//!
//! * each iteration factorizes A = K + μM (M the mass matrix, a positive definite metric) with
//!   the smallest shift μ ≥ 0 for which the Cholesky factorization succeeds (Levenberg–Marquardt
//!   / trust region; μ = 0 is a Newton step), and takes p = −A⁻¹r;
//! * a step is accepted when the actual decrease of Π is a fair share of the decrease the
//!   quadratic model predicts (ratio test), otherwise μ grows; μ shrinks after good steps;
//! * at a stationary point where K is not positive definite (a saddle: the symmetric branch past
//!   a bifurcation), a direction of negative curvature v (vᵀKv < 0, inverse iteration with the
//!   shifted factor) is followed downhill in energy;
//! * converged when the residual is below tolerance and K itself (μ = 0) is positive definite.
//!
//! Under displacement control of the load pattern (Qᵀx = U prescribed, λ the unknown reaction)
//! the same holds on the constraint plane: the steps keep Qᵀx = U and the test for positive
//! definiteness is made on K + k QQᵀ with a large k (positive definite exactly when K is on the
//! plane Qᵀp = 0), so that paths can pass the limit points of λ(U).

use super::linear::{FactorKind, SparseSolver};
use super::newton::{NonlinearSystem, SolveError};
use crate::assembly::SparseMatrix;

/// A static system with a potential.
pub trait EnergySystem: NonlinearSystem {
    /// Internal energy W(x) (strain + springs), whose gradient is the internal force of
    /// [`NonlinearSystem::residual`] at λ = 0.
    fn internal_energy(&mut self, x: &[f64]) -> f64;
    /// Reduced load vector Q per unit λ (r = ∇W − λQ).
    fn load_vector(&self) -> &[f64];
    /// Largest node motion (m) of a change `dx` of the unknowns.
    fn motion(&self, dx: &[f64]) -> f64;
}

/// What is prescribed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// The load factor λ.
    Force(f64),
    /// The work-conjugate displacement U = Qᵀx; λ follows.
    Displacement(f64),
}

/// Options of [`minimize`].
#[derive(Clone, Copy, Debug)]
pub struct MinimizeOptions {
    /// Relative residual tolerance (as in Newton: ‖r‖ ≤ tol·(‖λQ‖ + reaction) + rounding floor).
    pub tol_residual: f64,
    /// Iteration limit (factorizations of accepted and rejected steps).
    pub max_iterations: usize,
    /// Largest node motion of one step (m); longer steps are rejected and μ grows.
    pub max_step: f64,
}

/// Outcome of a converged minimization.
#[derive(Clone, Debug, Default)]
pub struct MinimizeReport {
    /// Iterations (residual and tangent evaluations).
    pub iterations: usize,
    /// Final residual norm.
    pub residual: f64,
    /// Load factor at the solution (the reaction under displacement control).
    pub lambda: f64,
    /// Iterations whose tangent needed a shift (K not positive definite or step too long).
    pub shifted: usize,
    /// Steps along a direction of negative curvature (saddles left).
    pub escapes: usize,
    /// Converged where the tangent failed the positive-definiteness test by rounding only (no
    /// direction of negative curvature lowers the energy measurably).
    pub marginal: bool,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Deterministic pseudo-random start vector for inverse iteration (no symmetry of the model).
fn start_vector(n: usize) -> Vec<f64> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// Minimizes the potential from `x` (updated in place) under `control`; `lambda` is the start
/// (and, under force control, fixed) load factor. `metric` is a positive definite matrix on the
/// system's pattern (the mass matrix). On error `x` is unspecified.
pub fn minimize<S: EnergySystem>(
    system: &mut S,
    solver: &mut SparseSolver,
    metric: &SparseMatrix,
    x: &mut [f64],
    control: Control,
    lambda: f64,
    opts: &MinimizeOptions,
) -> Result<MinimizeReport, SolveError> {
    let n = x.len();
    let q = system.load_vector().to_vec();
    let displacement = matches!(control, Control::Displacement(_));
    let mut lambda = match control {
        Control::Force(l) => l,
        Control::Displacement(_) => lambda,
    };
    // Positions of the entries of QQᵀ in the pattern (displacement control only).
    let nz: Vec<usize> = (0..n).filter(|&i| q[i] != 0.0).collect();
    let mut qq = Vec::new();
    if displacement {
        for &i in &nz {
            for &j in &nz {
                if i >= j {
                    let pos = system.pattern().position(i, j).ok_or_else(|| {
                        SolveError::Linear(super::linear::LinearError::Symbolic(
                            "the sparse pattern has no load stencil: displacement control unavailable"
                                .into(),
                        ))
                    })?;
                    qq.push((pos, q[i] * q[j]));
                }
            }
        }
    }
    let qq_norm2 = dot(&q, &q).max(f64::MIN_POSITIVE);
    // Positions of the diagonal entries (first of each lower CSC column).
    let diag: Vec<usize> = system.pattern().col_ptr[..n].to_vec();
    let nnz = system.pattern().nnz();
    let metric_scale = diag.iter().map(|&d| metric.values[d]).fold(0.0, f64::max);
    let mut r = vec![0.0; n];
    let mut rt = vec![0.0; n];
    let mut p = vec![0.0; n];
    let mut a = vec![0.0; n];
    let mut xt = vec![0.0; n];
    let mut values = vec![0.0; nnz];
    let mut k = vec![0.0; nnz];
    let mut mu = 0.0f64;
    let mut report = MinimizeReport::default();
    let mut w = system.internal_energy(x);
    let mut first = true;
    let mut search_failed = false;
    for it in 0..opts.max_iterations {
        report.iterations = it + 1;
        let norms = system.residual_and_tangent(x, lambda, &mut r);
        if !norms.residual.is_finite() {
            return Err(SolveError::Diverged { iteration: it });
        }
        k.copy_from_slice(system.tangent_values());
        let diag_max = diag.iter().map(|&d| k[d].abs()).fold(0.0, f64::max);
        // Penalty of the positive-definiteness test on the plane QᵀΔx = 0 (as stiff as the
        // stiffest coordinate, whatever the scale of Q).
        let kq = diag_max.max(f64::MIN_POSITIVE) / qq_norm2;
        let mu0 = 1e-8 * diag_max / metric_scale.max(f64::MIN_POSITIVE);
        let g = match control {
            Control::Displacement(u) => dot(&q, x) - u,
            Control::Force(_) => 0.0,
        };
        let scale = (norms.load + norms.reaction).max(f64::MIN_POSITIVE);
        let floor = if first { 0.0 } else { norms.floor };
        let gscale = match control {
            // The size of the terms of Qᵀx (independent of the coordinate origin's offset).
            Control::Displacement(u) => q
                .iter()
                .zip(x.iter())
                .map(|(a, b)| (a * b).abs())
                .sum::<f64>()
                .max(u.abs())
                .max(1e-30),
            Control::Force(_) => 1.0,
        };
        let restoring = displacement && g.abs() > opts.tol_residual * gscale;
        let small = norms.residual <= opts.tol_residual * scale + floor && !restoring;
        report.residual = norms.residual;
        // Newton (μ = 0) where the tangent is positive definite, else the smallest shift that
        // makes it so (growing from the last one); after a failed line search the shift also
        // applies to a positive definite tangent (a shorter, more gradient-like step).
        let mut mu_try = if search_failed && !small { mu } else { 0.0 };
        let stable = loop {
            shifted(&mut values, &k, metric, mu_try, &qq, kq);
            // A matrix that no factorization takes (exactly singular) is shifted like an
            // indefinite one.
            let kind = solver.factorize(&values).unwrap_or(FactorKind::Lu);
            if kind == FactorKind::Cholesky {
                // Stability is judged (and only needed) where the residual is small, with μ = 0.
                break mu_try == 0.0;
            }
            mu_try = if mu_try == 0.0 {
                (0.25 * mu).max(mu0)
            } else {
                mu_try * 4.0
            };
            if !mu_try.is_finite() || mu_try > 1e20 * mu0.max(f64::MIN_POSITIVE) {
                return Err(SolveError::NotConverged {
                    iterations: it,
                    residual: norms.residual,
                });
            }
        };
        mu = mu_try;
        if !stable {
            report.shifted += 1;
        }
        if small && stable && !first {
            report.residual = norms.residual;
            report.lambda = lambda;
            return Ok(report);
        }
        if small && !stable {
            // A saddle: leave it along a direction of negative curvature.
            // The smallest shift that keeps A positive definite (halving μ): inverse iteration
            // then converges fast to the lowest mode.
            for _ in 0..20 {
                let half = 0.5 * mu;
                if half < mu0 {
                    break;
                }
                shifted(&mut values, &k, metric, half, &qq, kq);
                if solver.factorize(&values) == Ok(FactorKind::Cholesky) {
                    mu = half;
                } else {
                    break;
                }
            }
            shifted(&mut values, &k, metric, mu, &qq, kq);
            if solver.factorize(&values) != Ok(FactorKind::Cholesky) {
                return Err(SolveError::NotConverged {
                    iterations: it,
                    residual: norms.residual,
                });
            }
            let found = negative_curvature(solver, system.pattern(), metric, &k, &qq, kq)?;
            // Eigenvalues of (K, M) below this are rounding of the stiffest terms.
            let rq_noise = 1e-10 * diag_max / metric_scale.max(f64::MIN_POSITIVE);
            let (rq, mut v) = match found {
                Some((rq, v)) if rq < -rq_noise => (rq, v),
                // The factorization failed by rounding only: no direction of significant
                // negative curvature.
                _ => {
                    report.marginal = true;
                    report.lambda = lambda;
                    return Ok(report);
                }
            };
            if displacement {
                // Stay on the constraint plane QᵀΔx = 0.
                let c = dot(&q, &v) / qq_norm2;
                v.iter_mut().zip(&q).for_each(|(vi, qi)| *vi -= c * qi);
            }
            let m = system.motion(&v);
            if !(m > 0.0 && m.is_finite()) {
                return Err(SolveError::NotConverged {
                    iterations: it,
                    residual: norms.residual,
                });
            }
            let mut best = (0.0, 0.0);
            let mut s = 1e-3 * opts.max_step / m;
            for _ in 0..12 {
                for sign in [1.0, -1.0] {
                    for i in 0..n {
                        xt[i] = x[i] + sign * s * v[i];
                    }
                    let dw = system.internal_energy(&xt) - w - lambda * sign * s * dot(&q, &v);
                    if dw < best.0 {
                        best = (dw, sign * s);
                    }
                }
                if m * s * 2.0 > opts.max_step {
                    break;
                }
                s *= 2.0;
            }
            // The load term is computed directly; only W(x + sv) − W(x) carries rounding.
            let noise = 1e-13 * w.abs();
            if best.0 >= -noise {
                // A significant negative curvature without a measurable descent: not a minimum
                // that can be certified; the caller cuts the increment.
                let _ = rq;
                return Err(SolveError::NotConverged {
                    iterations: it,
                    residual: norms.residual,
                });
            }
            for i in 0..n {
                x[i] += best.1 * v[i];
            }
            w = system.internal_energy(x);
            report.escapes += 1;
            first = false;
            continue;
        }
        // Step p = −A⁻¹r, under displacement control with the bordering that keeps Qᵀx = U.
        for i in 0..n {
            p[i] = -r[i];
        }
        solver.solve_in_place(&mut p).map_err(SolveError::Linear)?;
        let mut dl = 0.0;
        if displacement {
            a.copy_from_slice(&q);
            solver.solve_in_place(&mut a).map_err(SolveError::Linear)?;
            let qa = dot(&q, &a);
            if qa == 0.0 || !qa.is_finite() {
                return Err(SolveError::Diverged { iteration: it });
            }
            dl = (-g - dot(&q, &p)) / qa;
            for i in 0..n {
                p[i] += dl * a[i];
            }
        }
        first = false;
        // The load-factor change of the step: A = K + μM + kq·QQᵀ and QᵀΔx = −g give
        // (K + μM)Δx = −r + (dl + kq·g)Q.
        let dl = if displacement { dl + kq * g } else { 0.0 };
        if restoring {
            // Restoring the constraint (the predictor of a new U) is taken whole.
            if !p.iter().all(|v| v.is_finite()) {
                return Err(SolveError::Diverged { iteration: it });
            }
            for i in 0..n {
                x[i] += p[i];
            }
            lambda += dl;
            w = system.internal_energy(x);
            continue;
        }
        // Backtracking on Π = W − λQᵀx (under displacement control Qᵀp = 0, so Π and W change
        // alike), with the step capped at `max_step` of node motion.
        let slope = dot(&r, &p);
        let noise = 1e-12 * w.abs().max(lambda.abs() * dot(&q, x).abs()).max(1e-300);
        let qp = dot(&q, &p);
        let mut alpha = (opts.max_step / system.motion(&p).max(f64::MIN_POSITIVE)).min(1.0);
        let mut accepted = false;
        for trial in 0..30 {
            for i in 0..n {
                xt[i] = x[i] + alpha * p[i];
            }
            let wt = system.internal_energy(&xt);
            let actual = wt - w - lambda * alpha * qp;
            let ok = if trial == 0 && (alpha * slope).abs() <= noise && actual.abs() <= 10.0 * noise
            {
                // Below the rounding of the energy (the end game of Newton, full steps only):
                // judge by the residual.
                let nt = system.residual(&xt, lambda + alpha * dl, &mut rt);
                nt.residual.is_finite() && nt.residual <= norms.residual.max(nt.floor)
            } else {
                wt.is_finite() && slope < 0.0 && actual <= 1e-4 * alpha * slope
            };
            if ok {
                x.copy_from_slice(&xt);
                lambda += alpha * dl;
                w = wt;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        search_failed = !accepted;
        if accepted {
            mu *= 0.25;
        } else {
            mu = (mu * 4.0).max(mu0);
        }
    }
    Err(SolveError::NotConverged {
        iterations: report.iterations,
        residual: report.residual,
    })
}

/// `values` = K + μM + kq·QQᵀ (the matrix every factorization of [`minimize`] takes).
fn shifted(
    values: &mut [f64],
    k: &[f64],
    metric: &SparseMatrix,
    mu: f64,
    qq: &[(usize, f64)],
    kq: f64,
) {
    values.copy_from_slice(k);
    if mu > 0.0 {
        for (v, m) in values.iter_mut().zip(&metric.values) {
            *v += mu * m;
        }
    }
    for &(pos, v) in qq {
        values[pos] += kq * v;
    }
}

/// A direction of negative curvature of K (+ kq·QQᵀ) from the current (shifted, positive
/// definite) factorization: inverse iteration v ← A⁻¹Mv converges to the eigenvector of the
/// lowest eigenvalue of (K, M). `None` when its Rayleigh quotient is not negative.
fn negative_curvature(
    solver: &mut SparseSolver,
    pattern: &crate::assembly::SparsePattern,
    metric: &SparseMatrix,
    k: &[f64],
    qq: &[(usize, f64)],
    kq: f64,
) -> Result<Option<(f64, Vec<f64>)>, SolveError> {
    let n = pattern.n;
    let mut kvals = vec![0.0; k.len()];
    shifted(&mut kvals, k, metric, 0.0, qq, kq);
    let kmat = SparseMatrix { values: kvals };
    let mut v = start_vector(n);
    let mut mv = vec![0.0; n];
    let mut kv = vec![0.0; n];
    let mut best: Option<(f64, Vec<f64>)> = None;
    for _ in 0..40 {
        metric.mul_vec(pattern, &v, &mut mv);
        v.copy_from_slice(&mv);
        solver.solve_in_place(&mut v).map_err(SolveError::Linear)?;
        metric.mul_vec(pattern, &v, &mut mv);
        let vm = dot(&v, &mv).sqrt();
        if !(vm > 0.0 && vm.is_finite()) {
            return Ok(None);
        }
        v.iter_mut().for_each(|c| *c /= vm);
        kmat.mul_vec(pattern, &v, &mut kv);
        let rq = dot(&v, &kv);
        if rq < 0.0 && best.as_ref().is_none_or(|b| rq < b.0) {
            best = Some((rq, v.clone()));
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::SparsePattern;
    use crate::solve::newton::{newton_solve, NewtonOptions, ResidualNorms};

    /// W(x, y) = ½k(x − y)² + ¼b y⁴ − ½c y²: a spring x–y in series with a double well in y,
    /// loaded on x. y = 0 is a saddle of Π for small loads; the minima are at y² ≈ c/b.
    struct Toy {
        pattern: SparsePattern,
        k: [f64; 3],
        load: Vec<f64>,
    }
    const KS: f64 = 10.0;
    const B: f64 = 4.0;
    const C: f64 = 1.0;

    impl Toy {
        fn new() -> Toy {
            Toy {
                pattern: SparsePattern::new(2, &[vec![Some(0), Some(1)]]),
                k: [0.0; 3],
                load: vec![1.0, 0.0],
            }
        }
        fn grad(x: &[f64]) -> [f64; 2] {
            let s = KS * (x[0] - x[1]);
            [s, -s + B * x[1].powi(3) - C * x[1]]
        }
    }
    impl NonlinearSystem for Toy {
        fn num_unknowns(&self) -> usize {
            2
        }
        fn pattern(&self) -> &SparsePattern {
            &self.pattern
        }
        fn residual(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms {
            let g = Toy::grad(x);
            r[0] = g[0] - lambda;
            r[1] = g[1];
            ResidualNorms {
                residual: dot(r, r).sqrt(),
                load: lambda.abs(),
                reaction: 1.0,
                floor: 0.0,
            }
        }
        fn residual_and_tangent(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms {
            // Lower CSC of [[k, −k], [−k, k + 3b y² − c]]: (0,0), (1,0), (1,1).
            self.k = [KS, -KS, KS + 3.0 * B * x[1] * x[1] - C];
            self.residual(x, lambda, r)
        }
        fn tangent_values(&self) -> &[f64] {
            &self.k
        }
    }
    impl EnergySystem for Toy {
        fn internal_energy(&mut self, x: &[f64]) -> f64 {
            0.5 * KS * (x[0] - x[1]).powi(2) + 0.25 * B * x[1].powi(4) - 0.5 * C * x[1].powi(2)
        }
        fn load_vector(&self) -> &[f64] {
            &self.load
        }
        fn motion(&self, dx: &[f64]) -> f64 {
            dx[0].abs().max(dx[1].abs())
        }
    }

    fn opts() -> MinimizeOptions {
        MinimizeOptions {
            tol_residual: 1e-12,
            max_iterations: 200,
            max_step: 0.2,
        }
    }

    #[test]
    fn leaves_a_saddle_that_newton_stays_on() {
        let mut toy = Toy::new();
        let mut solver = SparseSolver::new(&toy.pattern).unwrap();
        let metric = SparseMatrix {
            values: vec![1.0, 0.0, 1.0],
        };
        // Newton from the symmetric state stays at the unstable y = 0.
        let mut xn = vec![0.0, 0.0];
        newton_solve(
            &mut toy,
            &mut solver,
            &mut xn,
            0.0,
            &NewtonOptions::default(),
        )
        .unwrap();
        assert_eq!(xn[1], 0.0);
        let mut x = vec![0.0, 0.0];
        let rep = minimize(
            &mut toy,
            &mut solver,
            &metric,
            &mut x,
            Control::Force(0.0),
            0.0,
            &opts(),
        )
        .unwrap();
        assert!(rep.escapes >= 1, "{rep:?}");
        let y = (C / B).sqrt();
        assert!(
            (x[1].abs() - y).abs() < 1e-10 && (x[0] - x[1]).abs() < 1e-10,
            "{x:?}"
        );
    }

    #[test]
    fn snaps_under_force_and_follows_under_displacement_control() {
        let mut toy = Toy::new();
        let mut solver = SparseSolver::new(&toy.pattern).unwrap();
        let metric = SparseMatrix {
            values: vec![1.0, 0.0, 1.0],
        };
        // Equilibrium: λ = k(x − y) = b y³ − c y. From the left well (y < 0) λ(y) has a limit
        // point at y = −√(c/3b), λ* = 2c/3·√(c/3b): just beyond it the left well is gone.
        let ystar = -(C / (3.0 * B)).sqrt();
        let lstar = B * ystar.powi(3) - C * ystar;
        let y0 = -(C / B).sqrt();
        let mut x = vec![y0, y0];
        let rep = minimize(
            &mut toy,
            &mut solver,
            &metric,
            &mut x,
            Control::Force(1.01 * lstar),
            1.01 * lstar,
            &opts(),
        )
        .unwrap();
        // Snapped to the right well, a stable equilibrium at the same load.
        assert!(x[1] > 0.4, "{x:?} {rep:?}");
        let l = 1.01 * lstar;
        assert!((B * x[1].powi(3) - C * x[1] - l).abs() < 1e-10);
        assert!(3.0 * B * x[1] * x[1] - C > 0.0);
        // Under displacement control the unstable stretch between the limit points is traced:
        // x = U, and the reaction is the analytic λ(U) of the branch.
        let mut x = vec![y0, y0];
        let mut lambda = 0.0;
        let ys: Vec<f64> = (0..=20)
            .map(|i| y0 + (0.0 - y0) * i as f64 / 20.0)
            .collect();
        for y in ys {
            let lam = B * y.powi(3) - C * y;
            let u = y + lam / KS;
            let rep = minimize(
                &mut toy,
                &mut solver,
                &metric,
                &mut x,
                Control::Displacement(u),
                lambda,
                &opts(),
            )
            .unwrap();
            lambda = rep.lambda;
            assert!((x[0] - u).abs() < 1e-12);
            assert!((x[1] - y).abs() < 1e-8, "{} vs {y}", x[1]);
            assert!((lambda - lam).abs() < 1e-9, "{lambda} vs {lam}");
        }
    }
}
