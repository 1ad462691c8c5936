//! Stable equilibria as local minima of the potential energy.
//!
//! A conservative structure under a dead load λQ is in stable equilibrium where the potential
//! Π(x) = W(x) − λ Qᵀx has a local minimum: r = ∇Π = 0 and the tangent K = ∇²Π positive
//! definite. Newton's method finds any stationary point, stable or not; on a path that passes a
//! limit point or a bifurcation it stays on the unstable branch (or wanders). A slowly loaded
//! real structure instead snaps to a neighbouring minimum. This solver follows that physics:
//!
//! * the iteration matrix is A = K(x_A) + μM (M the mass matrix, a positive definite metric),
//!   LLᵀ-factorized with the smallest shift μ ≥ 0 for which the factorization succeeds
//!   (Levenberg–Marquardt / trust region; μ = 0 is a Newton step). It is **kept**
//!   ([`IterationMatrix`]) across iterations, increments and steps: each iteration costs one
//!   residual and one triangular solve, p = −A⁻¹r (modified Newton; under force control the
//!   kept factor is corrected by the BFGS pairs of the call's accepted steps,
//!   [`super::quasi_newton`]), and the tangent is
//!   re-assembled and refactorized only when the residual contracts by less than
//!   [`MinimizeOptions::refresh_ratio`] per iteration (for the factor a call starts with:
//!   and the next correction is not short, [`MinimizeOptions::contraction`]), a line search
//!   fails, or at the solution to certify stability;
//! * a step is accepted when Π falls by a fair share of its predicted decrease (Armijo
//!   backtracking; the energy and the residual of a trial point come from one pass over the
//!   elements, so the accepted trial's residual is the next iteration's);
//! * at a stationary point where K is not positive definite (a saddle: the symmetric branch past
//!   a bifurcation), a direction of negative curvature v (vᵀKv < 0, inverse iteration with the
//!   shifted factor) is followed downhill in energy;
//! * converged when the residual is below tolerance and K is positive definite: certified by a
//!   fresh LLᵀ of K at the solution, or, when the solution moved by less than
//!   [`MinimizeOptions::stale_motion`] from the point of the kept unshifted (so positive
//!   definite) factor, by that factor. The second case is the small step of a controller's
//!   loop: it costs about one residual and one solve; a loss of stability is then seen at the
//!   latest after that much motion.
//!
//! Under displacement control of the load pattern (Qᵀx = U prescribed, λ the unknown reaction)
//! the same holds on the constraint plane: the steps keep Qᵀx = U and the test for positive
//! definiteness is made on K + k QQᵀ with a large k (positive definite exactly when K is on the
//! plane Qᵀp = 0), so that paths can pass the limit points of λ(U).

use std::time::Instant;

use super::linear::{LinearError, SparseSolver};
use super::newton::{NonlinearSystem, ResidualNorms, SolveError};
use super::quasi_newton::QuasiNewton;
use super::timing::Counters;
use crate::assembly::{SparseMatrix, SparsePattern};

/// A static system with a potential.
pub trait EnergySystem: NonlinearSystem {
    /// Internal energy W(x) (strain + springs), whose gradient is the internal force of
    /// [`NonlinearSystem::residual`] at λ = 0.
    fn internal_energy(&mut self, x: &[f64]) -> f64;
    /// W(x) and the residual r(x, λ) in one evaluation (no tangent).
    fn energy_and_residual(
        &mut self,
        x: &[f64],
        lambda: f64,
        r: &mut [f64],
    ) -> (f64, ResidualNorms) {
        let w = self.internal_energy(x);
        (w, self.residual(x, lambda, r))
    }
    /// Reduced load vector Q per unit λ (r = ∇W − λQ).
    fn load_vector(&self) -> &[f64];
    /// Largest node motion (m) of a change `dx` of the unknowns.
    fn motion(&self, dx: &[f64]) -> f64;
    /// Whether the model represents the change from `from` to `to` (a trial step, a converged
    /// time step): `Err(reason)` where it does not, e.g. a crease folding through itself, past
    /// a contact barrier whose energy a finite step can jump over. Line searches shorten such
    /// a trial as if its energy had risen.
    fn admissible(&self, _from: &[f64], _to: &[f64]) -> Result<(), String> {
        Ok(())
    }
    /// The material (strain-rate) stiffness at `x` on the tangent pattern, written into `out`:
    /// the tangent without its stress terms, zero on rigid velocities (objective damping).
    /// `false` where the model has none.
    fn material_stiffness(&mut self, _x: &[f64], _out: &mut [f64]) -> bool {
        false
    }
    /// The material stiffness at `x` times velocities `v` ([`Self::material_stiffness`] without
    /// forming it), written into `out`; `false` where the model has none.
    fn material_force(&mut self, _x: &[f64], _v: &[f64], _out: &mut [f64]) -> bool {
        false
    }
}

/// What is prescribed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// The load factor λ.
    Force(f64),
    /// The work-conjugate displacement U = Qᵀx; λ follows.
    Displacement(f64),
}

/// Options of [`minimize`]; plain data.
#[derive(Clone, Copy, Debug)]
pub struct MinimizeOptions {
    /// Relative residual tolerance (as in Newton: ‖r‖ ≤ tol·(‖λQ‖ + reaction) + rounding floor).
    /// Default 1e-10.
    pub tol_residual: f64,
    /// Iteration limit (directions computed, with a kept or a fresh matrix). Default 200.
    pub max_iterations: usize,
    /// Largest node motion of one step (m); longer steps are scaled down. Default ∞.
    pub max_step: f64,
    /// A step that reduces the residual norm by less than this factor (or needs a shorter
    /// step than the full one) is followed by a new tangent (with the factor a call starts
    /// with, unless the next correction is short: [`Self::contraction`]); after a faster one
    /// the matrix is kept. Default 0.5: the end game of Newton's method and the small steps of a
    /// controller's loop, where a quasi-Newton iteration (one residual, one solve) gains a bit
    /// or more at a tenth of a tangent's cost.
    pub refresh_ratio: f64,
    /// Node motion (m) from the point of the kept unshifted factor up to which a converged state
    /// is accepted as stable without a new tangent. Default 0: every solution certified.
    pub stale_motion: f64,
    /// BFGS pairs that correct the kept factor within a call, under force control
    /// ([`QuasiNewton`]; 0: plain modified Newton). Default 5: on the Miura-ori ramp
    /// (`membrane bench --paths`, scene defaults) 405 against 424 tangents and 931 against 1048
    /// iterations at 4×4, 341 against 362 and 803 against 869 at 8×8.
    pub quasi_newton: usize,
    /// Node motion (m) from the start beyond which an accepted iterate ends the minimization
    /// with [`SolveError::Travelled`]. Default ∞. A path follower that would discard a
    /// solution so far from its predictor (a jump it cuts) saves the rest of the iterations:
    /// crossing a snap takes tens of shifted tangents.
    pub max_travel: f64,
    /// A minimization under force control that can end early (`max_travel` finite) also ends
    /// with [`SolveError::NotConverged`] when it is stuck: over the last [`STALL_ITERATIONS`]
    /// iterations the residual fell by less than 1% and no step moved the nodes by more than
    /// `stall_motion` (m). Default 0 (never). Such a minimization would only end at its
    /// iteration limit: on the 16×16 Miura-ori ramp one ran 53 iterations with steps of
    /// 3e-8 m down to 1e-21 m, behind shifts of 1e13 to 1e30, before its limit of 60.
    pub stall_motion: f64,
    /// A shifted factor (K + μM, μ > 0, where K is not positive definite) serves up to this many
    /// further iterations while each of its full steps lowers the residual, before a new tangent
    /// is assembled. Default 4. Such iterations crawl (the residual falls by about 1% per
    /// iteration where a large shift damps the soft modes), and a new tangent at every one of
    /// them cost an assembly and two to three LLᵀ attempts of the shift search: on the Z-fold
    /// 20×10 ramp one increment took 32 tangents and 90 factorizations so (`membrane bench
    /// --paths`, tangents / factorizations, 0 against 4: Z-fold 186/257 → 158/191, 16×16 878/1578
    /// → 669/1033, 10×10 459/593 → 482/640, 8×8 341/376 → 341/369, 4×4 356/415 → 356/408;
    /// 8: 156/181, 629/899, 522/709, 341/369, 356/408). The shifted factor of an escape from
    /// a saddle serves its next step only.
    pub shifted_reuse: usize,
    /// Natural monotonicity test (Deuflhard's simplified Newton correction, in the factor's
    /// energy norm) for the factor a call starts with: a full step with it whose residual fell
    /// by less than `refresh_ratio` keeps the factor when the next correction with it is short,
    /// √(−r₊ᵀp₊) ≤ `contraction` × √(−rᵀp) (r, r₊ the residuals before and after the step, p,
    /// p₊ the directions from them: √(rᵀA⁻¹r) without BFGS pairs; with them each in the
    /// inverse corrected by the pairs of its iteration, the next one holding one pair more),
    /// and else a new tangent is assembled as before. The residual's norm weighs the membranes'
    /// stiff forces; a step along a soft mode raises them to second order while the
    /// energy-norm correction, what Newton's convergence is about, shrinks. Default 0.5 (0:
    /// off). Only until the call assembles its first tangent: the small steps of a
    /// controller's loop, which start from the kept factor. Measured (`membrane bench
    /// --stepping 4,8`, tangents per 1 mN step, off against 0.5): 4×4 uniform 0.81 → 0.55,
    /// 8×8 graded 0.61 → 0.53, 8×8 uniform 1.09 → 0.77, 4×4 graded 0.30 → 0.30; 0.25 and 0.75:
    /// 0.60, 0.57, 0.86 and 0.54, 0.55, 0.74. For every iterate (the ramps' increments, which
    /// start with a new tangent) it moved the ramps' work by −15% to +11% per mesh
    /// (`membrane bench --paths`, tangents: 4×4 356 → 302, 8×8 341 → 333, 10×10 482 → 427,
    /// 16×16 669 → 736, Z-fold 20×10 158 → 176).
    pub contraction: f64,
}

/// The window of [`MinimizeOptions::stall_motion`].
pub const STALL_ITERATIONS: usize = 8;

impl Default for MinimizeOptions {
    fn default() -> Self {
        MinimizeOptions {
            tol_residual: 1e-10,
            max_iterations: 200,
            max_step: f64::INFINITY,
            refresh_ratio: 0.5,
            stale_motion: 0.0,
            quasi_newton: 5,
            max_travel: f64::INFINITY,
            stall_motion: 0.0,
            shifted_reuse: 4,
            contraction: 0.5,
        }
    }
}

/// Outcome of a converged minimization.
#[derive(Clone, Debug, Default)]
pub struct MinimizeReport {
    /// Iterations (directions computed).
    pub iterations: usize,
    /// Final residual norm.
    pub residual: f64,
    /// Load factor at the solution (the reaction under displacement control).
    pub lambda: f64,
    /// Tangents whose factorization needed a shift (K not positive definite or a failed search).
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

/// The iteration matrix that [`minimize`] keeps between iterations, increments and steps: an LLᵀ
/// factor of A = K(x_A) + μM (+ kq·QQᵀ under displacement control) with A⁻¹Q, and the counters
/// of the work done. Workspace: it can be dropped at any time ([`Self::invalidate`]); what it
/// was built from is [`Self::point`].
pub struct IterationMatrix {
    solver: SparseSolver,
    /// x_A (empty: no factor).
    at: Vec<f64>,
    mu: f64,
    /// The last nonzero shift that was needed (the next search starts near it).
    mu_last: f64,
    /// Whether A holds the QQᵀ block of displacement control.
    displacement: bool,
    kq: f64,
    diag_max: f64,
    /// A⁻¹Q.
    aq: Vec<f64>,
    /// Lower values of K(x_A), unshifted.
    k: Vec<f64>,
    values: Vec<f64>,
    scratch: Vec<f64>,
    /// Work done since construction.
    pub counters: Counters,
}

impl IterationMatrix {
    /// Symbolic analysis of the pattern (once); no factor yet.
    pub fn new(pattern: &SparsePattern) -> Result<IterationMatrix, LinearError> {
        Ok(Self::with_solver(SparseSolver::new(pattern)?, pattern))
    }

    /// Takes over a solver whose symbolic analysis is of `pattern` (one made for an earlier
    /// solve on the same system); whatever factor it holds is not used.
    pub fn with_solver(solver: SparseSolver, pattern: &SparsePattern) -> IterationMatrix {
        let nnz = pattern.nnz();
        IterationMatrix {
            solver,
            at: Vec::new(),
            mu: 0.0,
            mu_last: 0.0,
            displacement: false,
            kq: 0.0,
            diag_max: 0.0,
            aq: vec![0.0; pattern.n],
            k: vec![0.0; nnz],
            values: vec![0.0; nnz],
            scratch: vec![0.0; pattern.n],
            counters: Counters::default(),
        }
    }

    /// Drops the factor.
    pub fn invalidate(&mut self) {
        self.at.clear();
    }

    /// The shift of the last search that needed one (0: none yet), where the next search for a
    /// shift starts: history that a saved state carries ([`Self::set_shift_memory`]), so that
    /// a step restarted from it searches as it did the first time.
    pub fn shift_memory(&self) -> f64 {
        self.mu_last
    }

    /// Sets the memory of [`Self::shift_memory`] (a negative or non-finite value: 0).
    pub fn set_shift_memory(&mut self, mu: f64) {
        self.mu_last = if mu.is_finite() && mu > 0.0 { mu } else { 0.0 };
    }

    /// Where the kept factor is an unshifted (positive definite) tangent: its x_A.
    pub fn point(&self) -> Option<&[f64]> {
        (!self.at.is_empty() && self.mu == 0.0).then_some(self.at.as_slice())
    }

    /// A⁻¹Q of the kept factor (where there is one).
    pub fn load_compliance(&self) -> Option<&[f64]> {
        (!self.at.is_empty()).then_some(self.aq.as_slice())
    }

    /// Recomputes the kept A⁻¹Q for the system's (new) load vector, where there is a factor of
    /// force control (a factor with the displacement block is dropped instead).
    pub fn reload<S: EnergySystem>(&mut self, system: &S) -> Result<(), SolveError> {
        if self.at.is_empty() {
            return Ok(());
        }
        if self.displacement {
            self.invalidate();
            return Ok(());
        }
        self.aq.copy_from_slice(system.load_vector());
        self.solve(None)
    }

    /// Stored entries of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.solver.factor_nnz()
    }

    /// (largest node motion of A⁻¹Q, QᵀA⁻¹Q) of the kept factor: the tangent compliance of the
    /// load pattern where the factor is an unshifted tangent.
    pub fn compliance<S: EnergySystem>(&self, system: &S) -> Option<(f64, f64)> {
        if self.at.is_empty() {
            return None;
        }
        let m = system.motion(&self.aq);
        let c = dot(system.load_vector(), &self.aq);
        (m > 0.0 && m.is_finite() && c > 0.0).then_some((m, c))
    }

    /// Assembles K at `x` and factorizes A = K + μM (+ kq·QQᵀ) with the smallest shift
    /// μ ∈ {0} ∪ {μ_start·4ᵏ} that the LLᵀ takes (μ_start ≥ `mu_min`); keeps A⁻¹Q. Returns
    /// whether μ = 0 (K itself positive definite on the constraint plane).
    #[allow(clippy::too_many_arguments)]
    pub fn refresh<S: EnergySystem>(
        &mut self,
        system: &mut S,
        metric: &SparseMatrix,
        x: &[f64],
        lambda: f64,
        displacement: bool,
        mu_start: f64,
    ) -> Result<bool, SolveError> {
        let t0 = Instant::now();
        let mut scratch = std::mem::take(&mut self.scratch);
        let norms = system.residual_and_tangent(x, lambda, &mut scratch);
        self.scratch = scratch;
        self.counters.tangents += 1;
        self.counters.assembly += t0.elapsed().as_secs_f64();
        self.at.clear();
        if !norms.residual.is_finite() {
            return Err(SolveError::Diverged { iteration: 0 });
        }
        self.k.copy_from_slice(system.tangent_values());
        let pattern = system.pattern();
        let n = pattern.n;
        let diag = &pattern.col_ptr[..n];
        self.diag_max = diag.iter().map(|&d| self.k[d].abs()).fold(0.0, f64::max);
        let q = system.load_vector();
        let qq_norm2 = dot(q, q).max(f64::MIN_POSITIVE);
        // Penalty of the positive-definiteness test on the plane QᵀΔx = 0 (as stiff as the
        // stiffest coordinate, whatever the scale of Q).
        self.kq = if displacement {
            self.diag_max.max(f64::MIN_POSITIVE) / qq_norm2
        } else {
            0.0
        };
        self.factor(system, metric, x, displacement, mu_start, norms.residual)
    }

    /// Factorizes A = K + μM (+ kq·QQᵀ) of the K that [`Self::refresh`] assembled at `x`
    /// (kept unshifted in `k`) with the smallest shift in μ ∈ {0} ∪ {μ_start·4ᵏ}: after a
    /// failed line search from a fresh matrix, a larger shift needs no new assembly.
    fn factor<S: EnergySystem>(
        &mut self,
        system: &S,
        metric: &SparseMatrix,
        x: &[f64],
        displacement: bool,
        mu_start: f64,
        residual: f64,
    ) -> Result<bool, SolveError> {
        self.at.clear();
        let pattern = system.pattern();
        let q = system.load_vector();
        let mu0 = shift_floor(self.diag_max, metric, pattern);
        let mut mu = if mu_start > 0.0 {
            mu_start.max(mu0)
        } else {
            0.0
        };
        let qq = load_block(pattern, q, displacement)?;
        loop {
            shifted(&mut self.values, &self.k, metric, mu, &qq, self.kq);
            let t1 = Instant::now();
            let ok = self.solver.factorize_llt(&self.values);
            self.counters.factorizations += 1;
            self.counters.factorization += t1.elapsed().as_secs_f64();
            if ok {
                break;
            }
            // The search restarts near the last shift that was needed, but no higher than
            // 1e8 μ0: a shift needed at a wild trial state (a failed increment's iterate) would
            // otherwise start the search above its own limit at every later state.
            mu = if mu == 0.0 {
                (0.25 * self.mu_last).min(1e8 * mu0).max(mu0)
            } else {
                mu * 4.0
            };
            if !mu.is_finite() || mu > 1e20 * mu0.max(f64::MIN_POSITIVE) {
                self.mu_last = 0.0;
                return Err(SolveError::NotConverged {
                    iterations: 0,
                    residual,
                });
            }
        }
        self.mu = mu;
        if mu > 0.0 {
            self.mu_last = mu;
        }
        self.displacement = displacement;
        self.aq.copy_from_slice(q);
        self.solve(None)?;
        self.at.extend_from_slice(x);
        Ok(mu == 0.0)
    }

    /// Solves with the kept factor: `rhs` (or, when `None`, A⁻¹Q into the kept `aq`).
    fn solve(&mut self, rhs: Option<&mut [f64]>) -> Result<(), SolveError> {
        let t = Instant::now();
        let res = match rhs {
            Some(b) => self.solver.solve_in_place(b),
            None => self.solver.solve_in_place(&mut self.aq),
        };
        self.counters.solves += 1;
        self.counters.solve += t.elapsed().as_secs_f64();
        res.map_err(SolveError::Linear)
    }
}

/// Shifts below this are rounding of the stiffest terms: 1e-8 of the stiffest diagonal entry
/// in the metric's units.
fn shift_floor(diag_max: f64, metric: &SparseMatrix, pattern: &SparsePattern) -> f64 {
    let metric_scale = pattern.col_ptr[..pattern.n]
        .iter()
        .map(|&d| metric.values[d])
        .fold(0.0, f64::max);
    1e-8 * diag_max / metric_scale.max(f64::MIN_POSITIVE)
}

/// Positions and values of the entries of QQᵀ in the pattern (displacement control only).
fn load_block(
    pattern: &SparsePattern,
    q: &[f64],
    displacement: bool,
) -> Result<Vec<(usize, f64)>, SolveError> {
    let mut qq = Vec::new();
    if !displacement {
        return Ok(qq);
    }
    let nz: Vec<usize> = (0..q.len()).filter(|&i| q[i] != 0.0).collect();
    for &i in &nz {
        for &j in &nz {
            if i >= j {
                let pos = pattern.position(i, j).ok_or_else(|| {
                    SolveError::Linear(LinearError::Symbolic(
                        "the sparse pattern has no load stencil: displacement control unavailable"
                            .into(),
                    ))
                })?;
                qq.push((pos, q[i] * q[j]));
            }
        }
    }
    Ok(qq)
}

/// Minimizes the potential from `x` (updated in place) under `control`; `lambda` is the start
/// (and, under force control, fixed) load factor. `metric` is a positive definite matrix on the
/// system's pattern (the mass matrix); `kept` is the iteration matrix, used as it is when it
/// holds a factor and refreshed by the rules of the module docs. On error `x` is unspecified.
pub fn minimize<S: EnergySystem>(
    system: &mut S,
    kept: &mut IterationMatrix,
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
    let qq = load_block(system.pattern(), &q, displacement)?;
    let qq_norm2 = dot(&q, &q).max(f64::MIN_POSITIVE);
    let mut r = vec![0.0; n];
    let mut rt = vec![0.0; n];
    let mut p = vec![0.0; n];
    let mut xt = vec![0.0; n];
    let mut report = MinimizeReport::default();
    let eval =
        |system: &mut S, kept: &mut IterationMatrix, x: &[f64], lambda: f64, r: &mut [f64]| {
            let t = Instant::now();
            let out = system.energy_and_residual(x, lambda, r);
            kept.counters.residuals += 1;
            kept.counters.residual += t.elapsed().as_secs_f64();
            out
        };
    let (mut w, mut norms) = eval(system, kept, x, lambda, &mut r);
    // Whether a step was taken (before it, the rounding floor does not count: an uncorrected
    // start is accepted only on the tolerance itself).
    let mut stepped = false;
    // A new tangent is needed before the next direction; with the shift to start from.
    // A kept matrix from farther than `stale_motion` is replaced at once: over the motion of
    // an increment the membrane stresses, and with them the geometric stiffness, change so much
    // that it gives poor directions.
    let mut refresh_next = kept.at.is_empty()
        || kept.at.len() != n
        || kept.displacement != displacement
        || stale_motion(system, &kept.at, x, &mut xt) > opts.stale_motion;
    // A shift to start the next refresh from: nonzero only after a failed line search from a
    // fresh matrix.
    let mut mu_next = 0.0;
    // Whether kept.k is the tangent this call assembled at the current x (and λ): only then can
    // a failed line search from it be retried with a larger shift of the same K.
    let mut assembled_here = false;
    let mut qn = QuasiNewton::new(opts.quasi_newton);
    let mut qn_base = kept.counters.factorizations;
    // Iterations served by the current shifted factor after the one it was made for.
    let mut shifted_served = 0;
    // The energy-norm length √(−rᵀp) of the last full step with the factor the call started
    // with, when its residual fell slowly: the next correction decides whether it serves
    // (`contraction`).
    let mut pending_contraction: Option<f64> = None;
    let call_tangents = kept.counters.tangents;
    let start = if opts.max_travel.is_finite() {
        x.to_vec()
    } else {
        Vec::new()
    };
    let travelled = |system: &S, x: &[f64], tmp: &mut [f64], it: usize| {
        if start.is_empty() {
            return Ok(());
        }
        let motion = stale_motion(system, &start, x, tmp);
        if motion > opts.max_travel {
            Err(SolveError::Travelled {
                iteration: it,
                motion,
            })
        } else {
            Ok(())
        }
    };
    // Per iteration: (residual at its start, node motion of its step).
    let mut history: std::collections::VecDeque<(f64, f64)> = std::collections::VecDeque::new();
    let stall_check = opts.stall_motion > 0.0 && !start.is_empty() && !displacement;
    for it in 0..opts.max_iterations {
        report.iterations = it + 1;
        report.residual = norms.residual;
        if !norms.residual.is_finite() {
            return Err(SolveError::Diverged { iteration: it });
        }
        let g = match control {
            Control::Displacement(u) => dot(&q, x) - u,
            Control::Force(_) => 0.0,
        };
        let scale = (norms.load + norms.reaction).max(f64::MIN_POSITIVE);
        let floor = if stepped { norms.floor } else { 0.0 };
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
        if small {
            // Stability: the kept unshifted factor at this very point, or near enough to it.
            if kept.mu == 0.0 && kept.at.len() == n && kept.displacement == displacement {
                let here = kept.at.as_slice() == &x[..];
                if here || stale_motion(system, &kept.at, x, &mut xt) <= opts.stale_motion {
                    report.lambda = lambda;
                    return Ok(report);
                }
            }
            if kept.refresh(system, metric, x, lambda, displacement, 0.0)? {
                report.lambda = lambda;
                return Ok(report);
            }
            report.shifted += 1;
            // A saddle: leave it along a direction of negative curvature.
            match escape(system, kept, metric, x, lambda, &q, &qq, qq_norm2, w, opts)? {
                Escape::Marginal => {
                    report.marginal = true;
                    report.lambda = lambda;
                    return Ok(report);
                }
                Escape::Moved => {
                    report.escapes += 1;
                    // The escape's shifted factor serves its next step only, as before
                    // `shifted_reuse` (which is for crawls).
                    shifted_served = opts.shifted_reuse;
                    pending_contraction = None;
                    if let Some(h) = history.back_mut() {
                        h.1 = f64::INFINITY;
                    }
                    assembled_here = false;
                    travelled(system, x, &mut xt, it)?;
                    (w, norms) = eval(system, kept, x, lambda, &mut r);
                    stepped = true;
                    refresh_next = false;
                    continue;
                }
            }
        }
        // Stuck (after the convergence test: a converged iterate is never called stuck).
        if stall_check {
            if history.len() == STALL_ITERATIONS {
                let (r_first, _) = history[0];
                let moved = history.iter().map(|h| h.1).fold(0.0, f64::max);
                if norms.residual > 0.99 * r_first && moved <= opts.stall_motion {
                    return Err(SolveError::NotConverged {
                        iterations: it,
                        residual: norms.residual,
                    });
                }
                history.pop_front();
            }
            history.push_back((norms.residual, 0.0));
        }
        let (fresh, dl) = loop {
            if refresh_next {
                shifted_served = 0;
                // A larger shift of the fresh tangent at this very point needs no new assembly.
                let ok = if mu_next > 0.0 && assembled_here {
                    kept.factor(system, metric, x, displacement, mu_next, norms.residual)?
                } else {
                    kept.refresh(system, metric, x, lambda, displacement, mu_next)?
                };
                assembled_here = true;
                if !ok {
                    report.shifted += 1;
                }
                refresh_next = false;
            }
            let fresh = kept.at.as_slice() == &x[..];
            // The pair of the last accepted step, where the factor is still the one it was
            // taken with (force control, unshifted).
            if kept.counters.factorizations != qn_base || displacement || kept.mu > 0.0 {
                qn.clear();
                qn_base = kept.counters.factorizations;
            } else {
                qn.update(&r);
            }
            // Step p = −A⁻¹r, under displacement control with the bordering that keeps
            // Qᵀx = U (under force control with the BFGS corrections of the kept factor).
            let dl = direction(kept, &mut qn, &r, &q, g, displacement, &mut p)
                .ok_or(SolveError::Diverged { iteration: it })??;
            // The natural monotonicity test: the correction too long, a new tangent here (the
            // solve just made is dropped).
            if let Some(before) = pending_contraction.take() {
                // A NaN, or a direction that is not one of descent, is not short.
                let after2 = -dot(&r, &p);
                let short = after2 >= 0.0 && after2.sqrt() <= opts.contraction * before;
                if !short {
                    refresh_next = true;
                    mu_next = 0.0;
                    continue;
                }
            }
            break (fresh, dl);
        };
        stepped = true;
        // The load-factor change of the step: A = K + μM + kq·QQᵀ and QᵀΔx = −g give
        // (K + μM)Δx = −r + (dl + kq·g)Q.
        let dl = if displacement { dl + kept.kq * g } else { 0.0 };
        if restoring {
            // Restoring the constraint (the predictor of a new U) is taken whole, unless it
            // steps over a barrier the energy cannot see (a crease's contact): then halved, and
            // the next iteration restores the rest of the constraint.
            if !p.iter().all(|v| v.is_finite()) {
                return Err(SolveError::Diverged { iteration: it });
            }
            let mut a = 1.0;
            loop {
                for i in 0..n {
                    xt[i] = x[i] + a * p[i];
                }
                if system.admissible(x, &xt).is_ok() {
                    break;
                }
                a *= 0.5;
                if a < 1e-9 {
                    return Err(SolveError::Diverged { iteration: it });
                }
            }
            x.copy_from_slice(&xt);
            assembled_here = false;
            lambda += a * dl;
            (w, norms) = eval(system, kept, x, lambda, &mut r);
            refresh_next = !fresh;
            mu_next = 0.0;
            continue;
        }
        // Backtracking on Π = W − λQᵀx (under displacement control Qᵀp = 0, so Π and W change
        // alike), with the step capped at `max_step` of node motion.
        let slope = dot(&r, &p);
        let noise = 1e-12 * w.abs().max(lambda.abs() * dot(&q, x).abs()).max(1e-300);
        let qp = dot(&q, &p);
        let p_motion = system.motion(&p);
        let mut alpha = (opts.max_step / p_motion.max(f64::MIN_POSITIVE)).min(1.0);
        let mut accepted = false;
        for trial in 0..30 {
            for i in 0..n {
                xt[i] = x[i] + alpha * p[i];
            }
            // A trial that steps over a barrier the energy cannot see (a crease folding
            // through its facets' contact) is shortened like one whose energy rose.
            if system.admissible(x, &xt).is_err() {
                alpha *= 0.5;
                continue;
            }
            let (wt, nt) = eval(system, kept, &xt, lambda + alpha * dl, &mut rt);
            let actual = wt - w - lambda * alpha * qp;
            let ok = if trial == 0 && (alpha * slope).abs() <= noise && actual.abs() <= 10.0 * noise
            {
                // Below the rounding of the energy (the end game of Newton, full steps only):
                // judge by the residual.
                nt.residual.is_finite() && nt.residual <= norms.residual.max(nt.floor)
            } else {
                wt.is_finite() && slope < 0.0 && actual <= 1e-4 * alpha * slope
            };
            if ok {
                let ratio = nt.residual / norms.residual.max(f64::MIN_POSITIVE);
                qn.record(|i| xt[i] - x[i], &r);
                if let Some(h) = history.back_mut() {
                    h.1 = alpha * p_motion;
                }
                x.copy_from_slice(&xt);
                assembled_here = false;
                lambda += alpha * dl;
                w = wt;
                std::mem::swap(&mut r, &mut rt);
                norms = nt;
                accepted = true;
                // The kept matrix serves while the residual contracts fast (Newton's end game,
                // small steps). A shifted one serves up to `shifted_reuse` more full steps
                // that lower the residual (a crawl through a region where K is not positive
                // definite), then a new tangent shows whether K is positive definite again.
                // The first step from the start keeps its matrix whatever it did (it removes the
                // predictor's error, the next step shows whether the matrix still serves).
                // A full step with the factor the call started with whose residual fell slowly
                // leaves the decision to the next correction (`contraction`).
                let shifted = kept.mu > 0.0;
                let natural = opts.contraction > 0.0
                    && !displacement
                    && alpha == 1.0
                    && slope < 0.0
                    && kept.counters.tangents == call_tangents;
                if shifted && trial == 0 && ratio < 1.0 && shifted_served < opts.shifted_reuse {
                    shifted_served += 1;
                } else if shifted || trial > 0 {
                    refresh_next = true;
                    mu_next = 0.0;
                } else if ratio > opts.refresh_ratio && it > 0 {
                    if natural {
                        pending_contraction = Some((-slope).sqrt());
                    } else {
                        refresh_next = true;
                        mu_next = 0.0;
                    }
                }
                break;
            }
            alpha *= 0.5;
        }
        if accepted {
            travelled(system, x, &mut xt, it)?;
        } else {
            // A kept matrix from elsewhere: a new tangent here. A fresh one: a larger shift
            // (a shorter, more gradient-like step).
            refresh_next = true;
            mu_next = if fresh {
                (kept.mu * 4.0).max(shift_floor(kept.diag_max, metric, system.pattern()))
            } else {
                0.0
            };
        }
    }
    Err(SolveError::NotConverged {
        iterations: report.iterations,
        residual: report.residual,
    })
}

/// The direction p = −A⁻¹r with the kept factor, under displacement control with the bordering
/// that keeps Qᵀ(x + p) = U (`g` = Qᵀx − U), under force control with the BFGS corrections of
/// `qn` (which holds no pairs under displacement control); returns the multiplier part dl of
/// the step. `None` when the bordering is singular.
fn direction(
    kept: &mut IterationMatrix,
    qn: &mut QuasiNewton,
    r: &[f64],
    q: &[f64],
    g: f64,
    displacement: bool,
    p: &mut [f64],
) -> Option<Result<f64, SolveError>> {
    for (pi, ri) in p.iter_mut().zip(r) {
        *pi = -ri;
    }
    if let Err(e) = qn.apply(p, |v| kept.solve(Some(v))) {
        return Some(Err(e));
    }
    if !displacement {
        return Some(Ok(0.0));
    }
    let qa = dot(q, &kept.aq);
    if qa == 0.0 || !qa.is_finite() {
        return None;
    }
    let dl = (-g - dot(q, p)) / qa;
    for (pi, ai) in p.iter_mut().zip(&kept.aq) {
        *pi += dl * ai;
    }
    Some(Ok(dl))
}

/// Largest node motion from `a` to `b` (`tmp` is scratch).
fn stale_motion<S: EnergySystem>(system: &S, a: &[f64], b: &[f64], tmp: &mut [f64]) -> f64 {
    for ((t, x), y) in tmp.iter_mut().zip(a).zip(b) {
        *t = y - x;
    }
    system.motion(tmp)
}

/// What leaving a saddle did.
enum Escape {
    /// No direction of significant negative curvature: the tangent failed the test by rounding.
    Marginal,
    /// `x` moved downhill along a direction of negative curvature.
    Moved,
}

/// At a stationary point whose tangent (just assembled into `kept`) is not positive definite:
/// finds the smallest shift that keeps A positive definite (halving μ: inverse iteration then
/// converges fast to the lowest mode), a direction of negative curvature, and moves `x` downhill
/// in energy along it. `kept` is left with the shifted factor at the old `x`.
#[allow(clippy::too_many_arguments)]
fn escape<S: EnergySystem>(
    system: &mut S,
    kept: &mut IterationMatrix,
    metric: &SparseMatrix,
    x: &mut [f64],
    lambda: f64,
    q: &[f64],
    qq: &[(usize, f64)],
    qq_norm2: f64,
    w: f64,
    opts: &MinimizeOptions,
) -> Result<Escape, SolveError> {
    let n = x.len();
    let mu0 = shift_floor(kept.diag_max, metric, system.pattern());
    let not_converged = || SolveError::NotConverged {
        iterations: 0,
        residual: f64::NAN,
    };
    let mut mu = kept.mu;
    for _ in 0..20 {
        let half = 0.5 * mu;
        if half < mu0 {
            break;
        }
        shifted(&mut kept.values, &kept.k, metric, half, qq, kept.kq);
        kept.counters.factorizations += 1;
        if kept.solver.factorize_llt(&kept.values) {
            mu = half;
        } else {
            break;
        }
    }
    shifted(&mut kept.values, &kept.k, metric, mu, qq, kept.kq);
    kept.counters.factorizations += 1;
    if !kept.solver.factorize_llt(&kept.values) {
        kept.invalidate();
        return Err(not_converged());
    }
    kept.mu = mu;
    kept.aq.copy_from_slice(q);
    kept.solve(None)?;
    let found = negative_curvature(
        &mut kept.solver,
        system.pattern(),
        metric,
        &kept.k,
        qq,
        kept.kq,
    )?;
    // Eigenvalues of (K, M) below this are rounding of the stiffest terms.
    let rq_noise = 1e-2 * mu0;
    let mut v = match found {
        Some((rq, v)) if rq < -rq_noise => v,
        // The factorization failed by rounding only: no direction of significant negative
        // curvature.
        _ => return Ok(Escape::Marginal),
    };
    if kept.kq > 0.0 {
        // Stay on the constraint plane QᵀΔx = 0.
        let c = dot(q, &v) / qq_norm2;
        v.iter_mut().zip(q).for_each(|(vi, qi)| *vi -= c * qi);
    }
    let m = system.motion(&v);
    if !(m > 0.0 && m.is_finite()) {
        return Err(not_converged());
    }
    let mut xt = vec![0.0; n];
    let mut best = (0.0, 0.0);
    let mut s = 1e-3 * opts.max_step.min(1e3 * m) / m;
    if !s.is_finite() || s <= 0.0 {
        s = 1e-3;
    }
    let qv = dot(q, &v);
    for _ in 0..12 {
        for sign in [1.0, -1.0] {
            for i in 0..n {
                xt[i] = x[i] + sign * s * v[i];
            }
            // Not over a barrier the energy cannot see (a crease's contact).
            if system.admissible(x, &xt).is_err() {
                continue;
            }
            let dw = system.internal_energy(&xt) - w - lambda * sign * s * qv;
            kept.counters.residuals += 1;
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
        // A significant negative curvature without a measurable descent: not a minimum that can
        // be certified; the caller cuts the increment.
        return Err(not_converged());
    }
    for i in 0..n {
        x[i] += best.1 * v[i];
    }
    Ok(Escape::Moved)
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

    /// A two-unknown energy for the tests: W(x), its gradient and its Hessian (lower CSC
    /// (0,0), (1,0), (1,1)), loaded by λ·`load`.
    struct TwoDof {
        pattern: SparsePattern,
        k: [f64; 3],
        load: Vec<f64>,
        energy: fn(&[f64]) -> f64,
        grad: fn(&[f64]) -> [f64; 2],
        hessian: fn(&[f64]) -> [f64; 3],
    }
    impl TwoDof {
        fn new(
            load: [f64; 2],
            energy: fn(&[f64]) -> f64,
            grad: fn(&[f64]) -> [f64; 2],
            hessian: fn(&[f64]) -> [f64; 3],
        ) -> TwoDof {
            TwoDof {
                pattern: SparsePattern::new(2, &[vec![Some(0), Some(1)]]),
                k: [0.0; 3],
                load: load.to_vec(),
                energy,
                grad,
                hessian,
            }
        }
    }
    impl NonlinearSystem for TwoDof {
        fn num_unknowns(&self) -> usize {
            2
        }
        fn pattern(&self) -> &SparsePattern {
            &self.pattern
        }
        fn residual(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms {
            let g = (self.grad)(x);
            r[0] = g[0] - lambda * self.load[0];
            r[1] = g[1] - lambda * self.load[1];
            ResidualNorms {
                residual: dot(r, r).sqrt(),
                load: lambda.abs(),
                reaction: 1.0,
                floor: 0.0,
            }
        }
        fn residual_and_tangent(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms {
            self.k = (self.hessian)(x);
            self.residual(x, lambda, r)
        }
        fn tangent_values(&self) -> &[f64] {
            &self.k
        }
    }
    impl EnergySystem for TwoDof {
        fn internal_energy(&mut self, x: &[f64]) -> f64 {
            (self.energy)(x)
        }
        fn load_vector(&self) -> &[f64] {
            &self.load
        }
        fn motion(&self, dx: &[f64]) -> f64 {
            dx[0].abs().max(dx[1].abs())
        }
    }

    /// W(x, y) = ½k(x − y)² + ¼b y⁴ − ½c y²: a spring x–y in series with a double well in y,
    /// loaded on x. y = 0 is a saddle of Π for small loads; the minima are at y² ≈ c/b.
    const KS: f64 = 10.0;
    const B: f64 = 4.0;
    const C: f64 = 1.0;
    fn toy() -> TwoDof {
        TwoDof::new(
            [1.0, 0.0],
            |x| 0.5 * KS * (x[0] - x[1]).powi(2) + 0.25 * B * x[1].powi(4) - 0.5 * C * x[1].powi(2),
            |x| {
                let s = KS * (x[0] - x[1]);
                [s, -s + B * x[1].powi(3) - C * x[1]]
            },
            |x| [KS, -KS, KS + 3.0 * B * x[1] * x[1] - C],
        )
    }

    /// The metric of the toy's minimizations (the identity, lower CSC).
    fn toy_metric() -> SparseMatrix {
        SparseMatrix {
            values: vec![1.0, 0.0, 1.0],
        }
    }

    /// Equilibrium: λ = k(x − y) = b y³ − c y. From the left well (y < 0, bottom y0 = −√(c/b))
    /// λ(y) has a limit point at y = −√(c/3b), λ* = 2c/3·√(c/3b): just beyond it the left well
    /// is gone. Returns (λ*, y0).
    fn limit_point() -> (f64, f64) {
        let ystar = -(C / (3.0 * B)).sqrt();
        (B * ystar.powi(3) - C * ystar, -(C / B).sqrt())
    }

    fn opts() -> MinimizeOptions {
        MinimizeOptions {
            tol_residual: 1e-12,
            max_iterations: 200,
            max_step: 0.2,
            ..MinimizeOptions::default()
        }
    }

    /// A crawl through the region where K is not positive definite (|y| < √(c/3b)) from
    /// y = −0.1 in steps of at most 0.01: the shifted factor serves the next iterations, far
    /// fewer tangents and factorizations than a new tangent at every one in as many
    /// iterations, the same minimum, certified.
    #[test]
    fn a_shifted_factor_serves_a_crawl() {
        let metric = toy_metric();
        let run = |reuse: usize| {
            let mut toy = toy();
            let mut kept = IterationMatrix::new(&toy.pattern).unwrap();
            let mut x = vec![-0.2, -0.1];
            let o = MinimizeOptions {
                max_step: 0.01,
                shifted_reuse: reuse,
                ..opts()
            };
            let rep = minimize(
                &mut toy,
                &mut kept,
                &metric,
                &mut x,
                Control::Force(0.0),
                0.0,
                &o,
            )
            .unwrap();
            assert!(kept.point().is_some(), "certified: {rep:?}");
            (x, kept.counters, rep)
        };
        let (x0, c0, r0) = run(0);
        let (x4, c4, r4) = run(4);
        let (_, y0) = limit_point();
        for x in [&x0, &x4] {
            assert!(
                (x[1] - y0).abs() < 1e-9 && (x[0] - y0).abs() < 1e-9,
                "{x:?}"
            );
        }
        assert!(r0.shifted >= 3, "the crawl is shifted: {r0:?}");
        // Measured: 41 tangents and 88 factorizations (19 shifted) against 25 and 43, both in 46
        // iterations.
        assert!(
            4 * c4.tangents <= 3 * c0.tangents && 2 * c4.factorizations <= c0.factorizations,
            "reuse 4: {c4:?} against 0: {c0:?} ({r4:?}, {r0:?})"
        );
        assert!(r4.iterations <= r0.iterations + 2, "{r4:?} against {r0:?}");
    }

    #[test]
    fn leaves_a_saddle_that_newton_stays_on() {
        let mut toy = toy();
        let mut solver = SparseSolver::new(&toy.pattern).unwrap();
        let metric = toy_metric();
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
        let mut kept = IterationMatrix::new(&toy.pattern).unwrap();
        let rep = minimize(
            &mut toy,
            &mut kept,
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

    /// A snap that moves farther than `max_travel` ends early with `Travelled` (after fewer
    /// iterations than the whole way takes), and the same minimization without the limit
    /// reaches the other well.
    #[test]
    fn a_minimization_that_travels_too_far_ends_early() {
        let toy_snap = |max_travel: f64| {
            let mut toy = toy();
            let mut kept = IterationMatrix::new(&toy.pattern).unwrap();
            let metric = toy_metric();
            let (lstar, y0) = limit_point();
            let l = 1.01 * lstar;
            let mut x = vec![y0, y0];
            let o = MinimizeOptions {
                max_travel,
                ..opts()
            };
            let res = minimize(
                &mut toy,
                &mut kept,
                &metric,
                &mut x,
                Control::Force(l),
                l,
                &o,
            );
            (res, x, y0)
        };
        let (full, x, y0) = toy_snap(f64::INFINITY);
        let full = full.unwrap();
        assert!(x[1] > 0.4, "{x:?}");
        let travel = (x[0] - y0).abs().max((x[1] - y0).abs());
        let limit = 0.3 * travel;
        let (res, xe, _) = toy_snap(limit);
        match res {
            Err(SolveError::Travelled { iteration, motion }) => {
                assert!(
                    motion > limit && iteration < full.iterations,
                    "{motion} {iteration}"
                );
                let m = (xe[0] - y0).abs().max((xe[1] - y0).abs());
                assert_eq!(m, motion);
            }
            other => panic!("expected Travelled, got {other:?}"),
        }
    }

    /// W(x) = −x with an iteration matrix of 1e20 (a shifted tangent far stiffer than the
    /// energy): every step is accepted, moves 1e-20 and leaves the residual at 1. With a stall
    /// motion the minimization ends after the window; without, at its iteration limit.
    struct Stuck {
        pattern: SparsePattern,
        k: [f64; 1],
        load: Vec<f64>,
        /// The residual norm is `decay^calls` (1: stuck).
        decay: f64,
        calls: i32,
    }
    impl NonlinearSystem for Stuck {
        fn num_unknowns(&self) -> usize {
            1
        }
        fn pattern(&self) -> &SparsePattern {
            &self.pattern
        }
        fn residual(&mut self, _x: &[f64], _lambda: f64, r: &mut [f64]) -> ResidualNorms {
            let size = self.decay.powi(self.calls);
            self.calls += 1;
            r[0] = -size;
            ResidualNorms {
                residual: size,
                load: 0.0,
                reaction: 1.0,
                floor: 0.0,
            }
        }
        fn residual_and_tangent(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms {
            self.residual(x, lambda, r)
        }
        fn tangent_values(&self) -> &[f64] {
            &self.k
        }
    }
    impl EnergySystem for Stuck {
        fn internal_energy(&mut self, x: &[f64]) -> f64 {
            -x[0]
        }
        fn load_vector(&self) -> &[f64] {
            &self.load
        }
        fn motion(&self, dx: &[f64]) -> f64 {
            dx[0].abs()
        }
    }

    #[test]
    fn a_stuck_minimization_ends_early() {
        let run_with = |stall_motion: f64, max_travel: f64, decay: f64| {
            let mut sys = Stuck {
                pattern: SparsePattern::new(1, &[vec![Some(0)]]),
                k: [1e20],
                load: vec![0.0],
                decay,
                calls: 0,
            };
            let mut kept = IterationMatrix::new(&sys.pattern).unwrap();
            let metric = SparseMatrix { values: vec![1.0] };
            let mut x = vec![0.0];
            let o = MinimizeOptions {
                max_iterations: 60,
                max_travel,
                stall_motion,
                ..opts()
            };
            let res = minimize(
                &mut sys,
                &mut kept,
                &metric,
                &mut x,
                Control::Force(0.0),
                0.0,
                &o,
            );
            (res, x[0])
        };
        let run = |stall_motion: f64| run_with(stall_motion, 1.0, 1.0);
        match run(1e-9) {
            (
                Err(SolveError::NotConverged {
                    iterations,
                    residual,
                }),
                x,
            ) => {
                assert_eq!(iterations, STALL_ITERATIONS, "{x}");
                assert_eq!(residual, 1.0);
                assert!(x > 0.0 && x < 1e-18, "{x}");
            }
            other => panic!("expected a stall, got {other:?}"),
        }
        match run(0.0) {
            (Err(SolveError::NotConverged { iterations, .. }), _) => assert_eq!(iterations, 60),
            other => panic!("expected the iteration limit, got {other:?}"),
        }
        // Steps longer than the stall motion are progress, whatever the residual does.
        match run(1e-21) {
            (Err(SolveError::NotConverged { iterations, .. }), _) => assert_eq!(iterations, 60),
            other => panic!("expected the iteration limit, got {other:?}"),
        }
        // A residual that falls by more than 1% over the window is progress too (0.998 per
        // evaluation, about 3% over 8 iterations); by less (0.9999), it is not.
        match run_with(1e-9, 1.0, 0.998) {
            (Err(SolveError::NotConverged { iterations, .. }), _) => assert_eq!(iterations, 60),
            other => panic!("expected the iteration limit, got {other:?}"),
        }
        match run_with(1e-9, 1.0, 0.9999) {
            (Err(SolveError::NotConverged { iterations, .. }), _) => {
                assert_eq!(iterations, STALL_ITERATIONS)
            }
            other => panic!("expected a stall, got {other:?}"),
        }
        // Only a minimization that may end early (a finite max_travel) is called stuck.
        match run_with(1e-9, f64::INFINITY, 1.0) {
            (Err(SolveError::NotConverged { iterations, .. }), _) => assert_eq!(iterations, 60),
            other => panic!("expected the iteration limit, got {other:?}"),
        }
    }

    #[test]
    fn snaps_under_force_and_follows_under_displacement_control() {
        let mut toy = toy();
        let mut kept = IterationMatrix::new(&toy.pattern).unwrap();
        let metric = toy_metric();
        let (lstar, y0) = limit_point();
        let mut x = vec![y0, y0];
        let rep = minimize(
            &mut toy,
            &mut kept,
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
                &mut kept,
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

    /// A shift needed at a wild state (a failed increment's iterate) does not keep later
    /// refreshes from finding their own: at the saddle y = 0 (K indefinite) the search finds a
    /// small shift although the last one was 1e40.
    #[test]
    fn a_huge_last_shift_does_not_poison_the_next_search() {
        let mut toy = toy();
        let metric = toy_metric();
        let mut kept = IterationMatrix::new(&toy.pattern).unwrap();
        kept.mu_last = 1e40;
        let pd = kept
            .refresh(&mut toy, &metric, &[0.0, 0.0], 0.0, false, 0.0)
            .unwrap();
        assert!(!pd, "K is indefinite at the saddle");
        assert!(kept.mu > 0.0 && kept.mu < 1e3, "shift {}", kept.mu);
    }

    #[test]
    fn kept_matrix_serves_many_small_increments_and_certifies_each_solution() {
        let mut toy = toy();
        let metric = toy_metric();
        let y0 = -(C / B).sqrt();
        // Certified every time (stale_motion = 0): one tangent per increment at most, fewer
        // iterations of Newton type than increments × iterations.
        let mut kept = IterationMatrix::new(&toy.pattern).unwrap();
        let mut x = vec![y0, y0];
        let steps = 20;
        for i in 1..=steps {
            let l = 0.05 * i as f64 / steps as f64;
            minimize(
                &mut toy,
                &mut kept,
                &metric,
                &mut x,
                Control::Force(l),
                l,
                &opts(),
            )
            .unwrap();
            // The equilibrium of the left well: λ = k(x − y) = b y³ − c y, y < 0, stable.
            assert!((B * x[1].powi(3) - C * x[1] - l).abs() < 1e-10);
            assert!((KS * (x[0] - x[1]) - l).abs() < 1e-10);
            assert_eq!(kept.point(), Some(&x[..]), "certified at the solution");
        }
        assert!(kept.counters.tangents <= steps + 1, "{:?}", kept.counters);
        // With a motion budget the small increments are accepted with the kept factor.
        let mut lazy = IterationMatrix::new(&toy.pattern).unwrap();
        let mut x = vec![y0, y0];
        let o = MinimizeOptions {
            stale_motion: 1.0,
            ..opts()
        };
        for i in 1..=steps {
            let l = 0.05 * i as f64 / steps as f64;
            minimize(
                &mut toy,
                &mut lazy,
                &metric,
                &mut x,
                Control::Force(l),
                l,
                &o,
            )
            .unwrap();
            assert!((B * x[1].powi(3) - C * x[1] - l).abs() < 1e-10);
        }
        assert!(
            lazy.counters.tangents < kept.counters.tangents / 2,
            "{:?} vs {:?}",
            lazy.counters,
            kept.counters
        );
    }

    /// W(u, v) = ½k_s(u + ½a v²)² + ½k_b v², loaded on v: a stiff "membrane" u whose stretch
    /// u + ½a v² a turn v of the soft "fold" makes at second order. The equilibrium is
    /// u = −½a v², v = λ/k_b.
    const FOLD_KS: f64 = 1e6;
    const FOLD_KB: f64 = 1.0;
    const FOLD_A: f64 = 1.0;
    fn fold_stretch(x: &[f64]) -> f64 {
        x[0] + 0.5 * FOLD_A * x[1] * x[1]
    }
    fn fold() -> TwoDof {
        TwoDof::new(
            [0.0, 1.0],
            |x| 0.5 * FOLD_KS * fold_stretch(x).powi(2) + 0.5 * FOLD_KB * x[1] * x[1],
            |x| {
                let e = fold_stretch(x);
                [FOLD_KS * e, FOLD_KS * e * FOLD_A * x[1] + FOLD_KB * x[1]]
            },
            |x| {
                let (e, v) = (fold_stretch(x), x[1]);
                [
                    FOLD_KS,
                    FOLD_KS * FOLD_A * v,
                    FOLD_KS * (FOLD_A * v).powi(2) + FOLD_KS * e * FOLD_A + FOLD_KB,
                ]
            },
        )
    }

    /// Small load steps of the fold from the kept factor (a controller's loop): each step's
    /// straight start stretches the stiff "membrane" at second order, so the residual falls
    /// slowly or rises while the energy-norm corrections shrink. Judged by the residual alone
    /// every step assembles a tangent; by the natural monotonicity test the kept factor serves
    /// most of them. The same equilibria.
    #[test]
    fn a_kept_factor_judged_by_its_corrections_serves_small_steps_of_a_fold() {
        let metric = toy_metric();
        let run = |contraction: f64| {
            let mut sys = fold();
            let mut kept = IterationMatrix::new(&sys.pattern).unwrap();
            let v0 = 0.3;
            let mut x = vec![-0.5 * FOLD_A * v0 * v0, v0];
            let o = MinimizeOptions {
                stale_motion: 1.0,
                contraction,
                tol_residual: 1e-10,
                ..opts()
            };
            for i in 0..=20 {
                let l = FOLD_KB * v0 + 3e-4 * i as f64;
                minimize(
                    &mut sys,
                    &mut kept,
                    &metric,
                    &mut x,
                    Control::Force(l),
                    l,
                    &o,
                )
                .unwrap();
                assert!((x[1] - l / FOLD_KB).abs() < 1e-9, "{x:?} at {l}");
                assert!(fold_stretch(&x).abs() < 1e-12, "{x:?} at {l}");
            }
            kept.counters
        };
        let (off, on, strict) = (run(0.0), run(0.5), run(1e-6));
        // Measured: 21 tangents (one a step) against 6.
        assert!(off.tangents >= 20, "{off:?}");
        assert!(3 * on.tangents <= off.tangents, "{on:?} against {off:?}");
        // A test no correction passes: every such step assembles its tangent as without the
        // test, after the one solve that judged the kept factor, and lands as well (above).
        assert_eq!(strict.tangents, off.tangents, "{strict:?} against {off:?}");
        assert!(strict.solves > off.solves, "{strict:?} against {off:?}");
    }
}
