//! Implicit time integration of M q̈ + C q̇ + f_int(q) = λ(t) Q + f_g (Eq. 15 with optional
//! Rayleigh damping C = α_M M + β_K K₀ and a constant load f_g such as gravity).
//!
//! The scheme is the generalized-α method in the form of Arnold & Brüls (2007, Multibody Syst.
//! Dyn. 18:185–202), the variant of Exudyn's `GeneralizedAlpha` solver: the equations of motion
//! hold at t_{n+1} with the physical acceleration q̈_{n+1}, and an algorithmic acceleration a
//! carries the α-weighting,
//!
//! ```text
//! (1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) q̈_{n+1} + α_f q̈_n
//! q_{n+1} = q_n + h v_n + h² (½ − β) a_n + h² β a_{n+1}
//! v_{n+1} = v_n + h (1 − γ) a_n + h γ a_{n+1}
//! ```
//!
//! with α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = ½ − α_m + α_f, β = ¼(1 − α_m + α_f)²
//! (Chung & Hulbert 1993): second order, unconditionally stable for linear problems, and ρ∞ the
//! spectral radius at h·ω → ∞ (1: no numerical dissipation, the trapezoidal rule; smaller values
//! damp the unresolved high frequencies). For linear problems it is the Chung–Hulbert scheme.
//!
//! Each step solves the equations of motion for q_{n+1} by Newton's method with the iteration
//! matrix S = K + c_M M + c_C C, c_M = (1 − α_m)/((1 − α_f) β h²), c_C = γ/(β h). The factor of S
//! is kept across iterations and steps (modified Newton) and refreshed when the corrections
//! contract by less than `refresh_ratio` per iteration or the step size has changed by more than
//! 25% since it was built; within a step the kept factor is corrected by the BFGS pairs of the
//! step's accepted iterations ([`QuasiNewton`]). The step size adapts to the local error estimate of the positions,
//! e = |β − γ/2 + 1/12| h² (a_{n+1} − a_n) (the h³ term of the displacement update against
//! Taylor's series, with a_{n+1} − a_n ≈ h q⃛), held to `tolerance` × the structure's size; a
//! step that does not converge or is too inaccurate is cut and retried, and steps land exactly on
//! the end of each call ([`Integrator::advance`]).
//!
//! Energies: the actuator and gravity work W_ext = ∫ f·dq and the damping dissipation
//! E_damping = ∫ vᵀCv dt = ∫ (Cv)·dq are integrated per step by the same trapezoidal rule on
//! the step's displacement, ½(f_n + f_{n+1})·Δq (quadratures, second order), so that
//! E_num = W_ext − ΔW_int − ΔE_kinetic − E_damping is the integrator's numerical dissipation.
//! (The rule ½h(vᵀCv)_n + ½h(vᵀCv)_{n+1} is not consistent with the scheme's Δq ≠ h v̄: on the
//! Z-fold under a sudden full load it overstated E_damping by 1.9e-2 J of 3.3 J and so made
//! E_num negative, −1.3e-2 J; with the force·Δq rule E_num is +6.2e-3 J at tolerance 1e-4 and
//! +1.6e-3 J at 1e-5.)

use std::time::Instant;

use super::linear::{LinearError, SparseSolver};
use super::minimize::EnergySystem;
use super::quasi_newton::QuasiNewton;
use super::timing::Counters;
use crate::assembly::{CompactMatrix, SparseMatrix, SparsePattern};

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The constants of the generalized-α method for a spectral radius ρ∞ ∈ [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaCoefficients {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub gamma: f64,
    pub beta: f64,
}

impl AlphaCoefficients {
    /// Chung–Hulbert's optimal choice for ρ∞ (clamped to [0, 1]).
    pub fn from_spectral_radius(rho_inf: f64) -> AlphaCoefficients {
        let r = rho_inf.clamp(0.0, 1.0);
        let alpha_m = (2.0 * r - 1.0) / (r + 1.0);
        let alpha_f = r / (r + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        AlphaCoefficients {
            alpha_m,
            alpha_f,
            gamma,
            beta,
        }
    }

    /// Coefficient of h²(a_{n+1} − a_n) in the local position error.
    pub fn error_constant(&self) -> f64 {
        (self.beta - 0.5 * self.gamma + 1.0 / 12.0).abs()
    }

    /// ∂q̈_{n+1}/∂q_{n+1}.
    pub fn mass_shift(&self, h: f64) -> f64 {
        (1.0 - self.alpha_m) / ((1.0 - self.alpha_f) * self.beta * h * h)
    }

    /// ∂v_{n+1}/∂q_{n+1}.
    pub fn damping_shift(&self, h: f64) -> f64 {
        self.gamma / (self.beta * h)
    }
}

/// Options of the integrator; plain data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorOptions {
    /// Spectral radius ρ∞ at infinite frequency (default 0.9: see the README's dynamics section
    /// for the measured effect of 1, 0.9 and 0.6).
    pub spectral_radius: f64,
    /// Local error of the positions per step, × the structure's size (default 1e-4).
    pub tolerance: f64,
    /// Fixed step size (s); 0 adapts the step to `tolerance` (default 0).
    pub fixed_step: f64,
    /// First step size (s), also after a restart (default 1e-4).
    pub initial_step: f64,
    /// Largest step (s) (default ∞).
    pub max_step: f64,
    /// Smallest step (s) below which a failing step is an error (default 1e-9).
    pub min_step: f64,
    /// The Newton iterations of a step stop when the estimated remaining position error is below
    /// this fraction of the local error tolerance (× size; with fixed steps, of `tolerance` ×
    /// size) (default 1e-2, with `refresh_ratio` 0.25; against 1e-4 and 0.5, measured on one
    /// core: the falling plate 8×8 for 1 s 6.2 s instead of 9.9 s with its corner as close to
    /// the reference (1.89 against 1.88 mm); the 4×4 Miura-ori slope 7.2 s instead of 8.4 s,
    /// ρ(t) within 7.2e-6 of a 1 ms, tolerance 1e-5 run (8.9e-6 before); the Z-fold 20×10 under
    /// a sudden full load 259 steps instead of 263, E_num +5.8e-3 J instead of +6.2e-3 J. The
    /// earlier finding that 1e-2 created energy there came from the damping-work quadrature,
    /// since corrected).
    pub newton_fraction: f64,
    /// Newton iterations per step attempt (default 25).
    pub max_iterations: usize,
    /// BFGS pairs that correct the kept factor within a step ([`QuasiNewton`]; 0: plain
    /// modified Newton). Default 5: the falling plate 8×8 for 1 s in 4944 against 5543
    /// iterations and 346 against 389 tangents (its corner 1.92 against 1.85 mm from the 0.5 ms
    /// history), the Miura-ori 10 s slope in 977 against 1034 tangents at 8×8 and 675 against
    /// 685 at 4×4 (`membrane bench --dynamics`); 2 and 10 pairs did the same.
    pub quasi_newton: usize,
    /// A correction that is not smaller than this fraction of the previous one triggers a new
    /// iteration matrix (default 0.25, see `newton_fraction`).
    pub refresh_ratio: f64,
    /// Rayleigh damping C = α_M M + β_K K₀ (K₀ the tangent where the integrator was built):
    /// α_M (1/s), default 0.
    pub rayleigh_mass: f64,
    /// β_K (s), default 0.
    pub rayleigh_stiffness: f64,
    /// The stiffness of β_K: false, the tangent K₀ where the integrator was built (classical
    /// Rayleigh damping; it also resists rigid rotations away from that state, K₀ being its
    /// linearization); true, the facets' material stiffness at the current state, the damping
    /// force β_K K_m(q) v ([`EnergySystem::material_force`]): Kelvin–Voigt damping of the
    /// strain rates, zero on rigid motion at any state, a dissipation (K_m is positive
    /// semi-definite). Its Jacobian in the iteration matrix is β_K K_m at the matrix's point
    /// (the dependence on q through K_m is left to the iterations). Default false.
    pub material_damping: bool,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        IntegratorOptions {
            spectral_radius: 0.9,
            tolerance: 1e-4,
            fixed_step: 0.0,
            initial_step: 1e-4,
            max_step: f64::INFINITY,
            min_step: 1e-9,
            newton_fraction: 1e-2,
            max_iterations: 25,
            quasi_newton: 5,
            refresh_ratio: 0.25,
            rayleigh_mass: 0.0,
            rayleigh_stiffness: 0.0,
            material_damping: false,
        }
    }
}

/// The dynamic state the integrator advances (plain data; a model keeps it in its FMU state).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct DynState {
    /// Time (s).
    pub t: f64,
    /// Unknowns.
    pub q: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Physical accelerations q̈ (the equations of motion hold with them).
    pub acc: Vec<f64>,
    /// Algorithmic accelerations a of the α-recursion.
    pub alg: Vec<f64>,
    /// Load factor λ the accelerations are consistent with.
    pub lambda: f64,
    /// Proposed size of the next step (s); 0: start with `initial_step`.
    pub h: f64,
    /// Work of the load λQ + f_g since the start (J).
    pub w_ext: f64,
    /// Energy dissipated by the damping C since the start (J).
    pub e_damping: f64,
}

/// Work counters of time integration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepCounters {
    /// Accepted steps.
    pub steps: usize,
    /// Step attempts rejected (error too large or Newton failed).
    pub rejected: usize,
    /// Newton iterations (all attempts).
    pub iterations: usize,
    /// Restarts of the α-recursion at a jump of the load.
    pub restarts: usize,
    /// Largest local error ratio of an accepted step (≤ 1 with adaptive steps).
    pub max_error_ratio: f64,
}

impl StepCounters {
    /// The steps, rejections, iterations and restarts since `earlier` (counters of the same
    /// integrator, taken before); the largest error ratio is this one's.
    pub fn since(&self, earlier: &StepCounters) -> StepCounters {
        StepCounters {
            steps: self.steps - earlier.steps,
            rejected: self.rejected - earlier.rejected,
            iterations: self.iterations - earlier.iterations,
            restarts: self.restarts - earlier.restarts,
            max_error_ratio: self.max_error_ratio,
        }
    }
}

/// Why a call could not reach its end time (the state is then unchanged).
#[derive(Clone, Debug, PartialEq)]
pub enum DynError {
    /// A step failed at the smallest step size.
    StepTooSmall { t: f64, h: f64 },
    /// The linear solver failed.
    Linear(String),
    /// Bad arguments (non-finite end time or load).
    BadArgument(String),
    /// The motion leaves what the model represents ([`EnergySystem::admissible`]) at every
    /// step size down to the smallest.
    Inadmissible { t: f64, reason: String },
}

impl std::fmt::Display for DynError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DynError::StepTooSmall { t, h } => write!(
                f,
                "time integration failed at t = {t} s: no convergence down to a step of {h:e} s"
            ),
            DynError::Linear(m) => write!(f, "linear solver: {m}"),
            DynError::BadArgument(m) => write!(f, "{m}"),
            DynError::Inadmissible { t, reason } => write!(f, "at t = {t} s: {reason}"),
        }
    }
}

impl std::error::Error for DynError {}

impl From<LinearError> for DynError {
    fn from(e: LinearError) -> Self {
        DynError::Linear(e.to_string())
    }
}

/// Generalized-α integrator of an [`EnergySystem`] with a constant mass matrix (workspace: the
/// factorizations and buffers; the state is [`DynState`]).
pub struct Integrator {
    pub opts: IntegratorOptions,
    coef: AlphaCoefficients,
    /// Length scale of the tolerance (m).
    size: f64,
    solver: SparseSolver,
    mass_solver: Option<SparseSolver>,
    mass: SparseMatrix,
    /// Its nonzeros, for the products (a third of the pattern's entries).
    mass_rows: CompactMatrix,
    /// C (None when there is no damping).
    damping: Option<SparseMatrix>,
    /// Constant load (reduced), e.g. gravity.
    gravity: Vec<f64>,
    values: Vec<f64>,
    /// Unknowns and step size of the kept iteration matrix (empty: none).
    factor_at: Vec<f64>,
    factor_h: f64,
    /// Work done.
    pub counters: Counters,
    pub steps: StepCounters,
    /// Residual buffer of the tangent assembly in [`Self::refresh`].
    scratch: Vec<f64>,
    /// M v buffer of material damping's force.
    mv: Vec<f64>,
    /// BFGS corrections of the kept factor within a step.
    qn: QuasiNewton,
}

/// `k ← α_M m + β_K k` over the values of two matrices (or vectors) on one pattern: the
/// Rayleigh combination of the mass and a stiffness.
fn rayleigh(opts: &IntegratorOptions, m: &[f64], k: &mut [f64]) {
    let (a, b) = (opts.rayleigh_mass, opts.rayleigh_stiffness);
    for (k, m) in k.iter_mut().zip(m) {
        *k = a * m + b * *k;
    }
}

impl Integrator {
    /// An integrator for `sys` with mass matrix `mass` (on the system's pattern), constant load
    /// `gravity` (reduced; empty for none), a length scale `size` (m) of the tolerance, and the
    /// tangent at `q0` for stiffness-proportional damping.
    pub fn new<S: EnergySystem>(
        sys: &mut S,
        mass: SparseMatrix,
        gravity: Vec<f64>,
        size: f64,
        q0: &[f64],
        opts: IntegratorOptions,
    ) -> Result<Integrator, DynError> {
        let n = sys.num_unknowns();
        let solver = SparseSolver::new(sys.pattern())?;
        let mut damping = None;
        if opts.material_damping && opts.rayleigh_stiffness != 0.0 {
            let mut c = SparseMatrix {
                values: vec![0.0; mass.values.len()],
            };
            if !sys.material_stiffness(q0, &mut c.values) {
                return Err(DynError::BadArgument(
                    "material damping: the model has no material stiffness (the stretch-normalized curvature)".into(),
                ));
            }
            rayleigh(&opts, &mass.values, &mut c.values);
            damping = Some(c);
        } else if opts.rayleigh_mass != 0.0 || opts.rayleigh_stiffness != 0.0 {
            let mut r = vec![0.0; n];
            sys.residual_and_tangent(q0, 0.0, &mut r);
            let mut values = sys.tangent_values().to_vec();
            rayleigh(&opts, &mass.values, &mut values);
            damping = Some(SparseMatrix { values });
        }
        let gravity = if gravity.is_empty() {
            vec![0.0; n]
        } else {
            gravity
        };
        Ok(Integrator {
            coef: AlphaCoefficients::from_spectral_radius(opts.spectral_radius),
            opts,
            size,
            values: vec![0.0; mass.values.len()],
            solver,
            mass_solver: None,
            mass_rows: CompactMatrix::from_symmetric(sys.pattern(), &mass),
            mass,
            damping,
            gravity,
            factor_at: Vec::new(),
            factor_h: 0.0,
            counters: Counters::default(),
            steps: StepCounters::default(),
            scratch: vec![0.0; n],
            mv: Vec::new(),
            qn: QuasiNewton::new(opts.quasi_newton),
        })
    }

    /// The mass matrix.
    pub fn mass(&self) -> &SparseMatrix {
        &self.mass
    }

    /// The constant load f_g.
    pub fn gravity(&self) -> &[f64] {
        &self.gravity
    }

    /// Kinetic energy ½ vᵀMv.
    pub fn kinetic_energy(&self, v: &[f64]) -> f64 {
        let mut mv = vec![0.0; v.len()];
        self.mass_rows.mul_vec(v, &mut mv);
        0.5 * dot(v, &mv)
    }

    /// Point and step size of the kept iteration matrix (empty: none).
    pub fn factor_point(&self) -> (&[f64], f64) {
        (&self.factor_at, self.factor_h)
    }

    /// Rebuilds the iteration matrix at `at` for step `h` (after a restore); empty `at` drops it.
    pub fn restore_factor<S: EnergySystem>(
        &mut self,
        sys: &mut S,
        at: &[f64],
        h: f64,
        lambda: f64,
    ) -> Result<(), DynError> {
        self.factor_at.clear();
        if !at.is_empty() {
            self.refresh(sys, at, h, lambda)?;
        }
        Ok(())
    }

    /// Drops the iteration matrix.
    pub fn invalidate(&mut self) {
        self.factor_at.clear();
    }

    /// Material damping: rebuilds C at `q` (counted as assembly time).
    fn damping_at<S: EnergySystem>(&mut self, sys: &mut S, q: &[f64]) {
        let t = Instant::now();
        if let Some(c) = &mut self.damping {
            if sys.material_stiffness(q, &mut c.values) {
                rayleigh(&self.opts, &self.mass.values, &mut c.values);
            }
        }
        self.counters.damping_assemblies += 1;
        self.counters.assembly += t.elapsed().as_secs_f64();
    }

    /// Whether the damping is the material one (state-dependent).
    fn material(&self) -> bool {
        self.opts.material_damping && self.damping.is_some() && self.opts.rayleigh_stiffness != 0.0
    }

    /// The damping force at (q, v): C v, or α_M M v + β_K K_m(q) v (material damping).
    fn damping_force<S: EnergySystem>(
        &mut self,
        sys: &mut S,
        q: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) {
        if !self.material() {
            self.cv(sys.pattern(), v, out);
            return;
        }
        let t = Instant::now();
        sys.material_force(q, v, out);
        let mut mv = std::mem::take(&mut self.mv);
        mv.resize(v.len(), 0.0);
        self.mass_rows.mul_vec(v, &mut mv);
        rayleigh(&self.opts, &mv, out);
        self.mv = mv;
        self.counters.residuals += 1;
        self.counters.residual += t.elapsed().as_secs_f64();
    }

    fn cv(&self, pattern: &SparsePattern, v: &[f64], out: &mut [f64]) {
        match &self.damping {
            Some(c) => c.mul_vec(pattern, v, out),
            None => out.iter_mut().for_each(|x| *x = 0.0),
        }
    }

    /// Makes `st.acc` consistent with the equations of motion at (q, v, λ) and restarts the
    /// α-recursion there (a = q̈): at the start, and where the load jumps.
    pub fn consistent_acceleration<S: EnergySystem>(
        &mut self,
        sys: &mut S,
        st: &mut DynState,
        lambda: f64,
    ) -> Result<(), DynError> {
        let n = st.q.len();
        if self.mass_solver.is_none() {
            let mut s = SparseSolver::new(sys.pattern())?;
            let t = Instant::now();
            s.factorize(&self.mass.values)?;
            self.counters.factorizations += 1;
            self.counters.factorization += t.elapsed().as_secs_f64();
            self.mass_solver = Some(s);
        }
        let mut r = vec![0.0; n];
        let t = Instant::now();
        sys.residual(&st.q, lambda, &mut r);
        self.counters.residuals += 1;
        self.counters.residual += t.elapsed().as_secs_f64();
        let mut cv = vec![0.0; n];
        if st.v.len() != n {
            st.v = vec![0.0; n];
        }
        self.damping_force(sys, &st.q, &st.v, &mut cv);
        let mut rhs: Vec<f64> = (0..n).map(|i| self.gravity[i] - r[i] - cv[i]).collect();
        self.mass_solver
            .as_mut()
            .expect("factorized above")
            .solve_in_place(&mut rhs)?;
        st.alg = rhs.clone();
        st.acc = rhs;
        st.lambda = lambda;
        self.steps.restarts += 1;
        Ok(())
    }

    fn refresh<S: EnergySystem>(
        &mut self,
        sys: &mut S,
        x: &[f64],
        h: f64,
        lambda: f64,
    ) -> Result<(), DynError> {
        let t0 = Instant::now();
        self.qn.new_base();
        sys.residual_and_tangent(x, lambda, &mut self.scratch);
        self.counters.tangents += 1;
        self.counters.assembly += t0.elapsed().as_secs_f64();
        if self.material() {
            // The Jacobian of the damping force at this point.
            self.damping_at(sys, x);
        }
        let (cm, cc) = (self.coef.mass_shift(h), self.coef.damping_shift(h));
        let k = sys.tangent_values();
        match &self.damping {
            None => {
                for ((v, k), m) in self.values.iter_mut().zip(k).zip(&self.mass.values) {
                    *v = k + cm * m;
                }
            }
            Some(d) => {
                for (((v, k), m), c) in self
                    .values
                    .iter_mut()
                    .zip(k)
                    .zip(&self.mass.values)
                    .zip(&d.values)
                {
                    *v = k + cm * m + cc * c;
                }
            }
        }
        let t1 = Instant::now();
        let res = self.solver.factorize(&self.values);
        self.counters.factorizations += 1;
        self.counters.factorization += t1.elapsed().as_secs_f64();
        self.factor_at.clear();
        res?;
        self.factor_at.extend_from_slice(x);
        self.factor_h = h;
        Ok(())
    }

    /// Advances `st` to `t_end` under the load factor `load(t)`; on error `st` is unchanged.
    /// A load that differs at the start from the one the accelerations belong to (a jump)
    /// restarts the α-recursion with consistent accelerations.
    pub fn advance<S: EnergySystem>(
        &mut self,
        sys: &mut S,
        st: &mut DynState,
        t_end: f64,
        load: &dyn Fn(f64) -> f64,
    ) -> Result<(), DynError> {
        if !t_end.is_finite() || t_end < st.t {
            return Err(DynError::BadArgument(format!(
                "end time {t_end} before the state's time {}",
                st.t
            )));
        }
        let mut s = st.clone();
        let lam0 = load(s.t);
        if !lam0.is_finite() {
            return Err(DynError::BadArgument(format!("load factor {lam0}")));
        }
        // A jump of the load (beyond rounding of the input's arithmetic) restarts the recursion.
        let jump = (lam0 - s.lambda).abs() > 1e-12 * lam0.abs().max(s.lambda.abs());
        if s.acc.len() != s.q.len() || !(lam0 - s.lambda).abs().is_finite() || jump {
            self.consistent_acceleration(sys, &mut s, lam0)?;
        }
        let span = (t_end - s.t).max(f64::MIN_POSITIVE);
        let adaptive = self.opts.fixed_step <= 0.0;
        let mut h_prop = if adaptive {
            if s.h > 0.0 {
                s.h
            } else {
                self.opts.initial_step
            }
        } else {
            self.opts.fixed_step
        }
        .min(self.opts.max_step);
        while s.t < t_end {
            let remaining = t_end - s.t;
            // Land on t_end: take the rest when it is within 1e-9 of a step past it, and
            // split the last two steps evenly rather than leave a sliver.
            let h = if h_prop >= remaining * (1.0 - 1e-9) {
                remaining
            } else if adaptive && 2.0 * h_prop > remaining {
                0.5 * remaining
            } else {
                h_prop
            };
            let last = h == remaining;
            let attempt = self.try_step(sys, &s, h, load)?;
            let inadmissible = attempt
                .as_ref()
                .and_then(|(next, _)| sys.admissible(&s.q, &next.q).err());
            match attempt.filter(|_| inadmissible.is_none()) {
                Some((next, ratio)) => {
                    let mut next = next;
                    next.t = if last { t_end } else { s.t + h };
                    s = next;
                    self.steps.steps += 1;
                    if !adaptive {
                        h_prop = self.opts.fixed_step.min(self.opts.max_step);
                    } else {
                        self.steps.max_error_ratio = self.steps.max_error_ratio.max(ratio);
                        let grow = (0.9 * ratio.max(1e-12).powf(-1.0 / 3.0)).clamp(0.2, 2.0);
                        // Keep the step (and its factor) unless it should grow by 1.5 or more.
                        if !(1.0..1.5).contains(&grow) {
                            h_prop = (h * grow).min(self.opts.max_step);
                        } else if !last {
                            h_prop = h;
                        }
                    }
                }
                None => {
                    self.steps.rejected += 1;
                    let cut = if adaptive { 0.25 } else { 0.5 };
                    h_prop = h * cut;
                    if h_prop < self.opts.min_step || h_prop < 1e-14 * span {
                        return Err(match inadmissible {
                            Some(reason) => DynError::Inadmissible { t: s.t, reason },
                            None => DynError::StepTooSmall { t: s.t, h },
                        });
                    }
                }
            }
        }
        s.h = if adaptive { h_prop } else { 0.0 };
        *st = s;
        Ok(())
    }

    /// One step of size h from `s`: `Some((state, error ratio))`, or `None` when Newton failed
    /// or the error is above tolerance (adaptive steps).
    fn try_step<S: EnergySystem>(
        &mut self,
        sys: &mut S,
        s: &DynState,
        h: f64,
        load: &dyn Fn(f64) -> f64,
    ) -> Result<Option<(DynState, f64)>, DynError> {
        let c = self.coef;
        let n = s.q.len();
        let lam1 = load(s.t + h);
        let debug = std::env::var_os("MEMBRANE_DEBUG").is_some();
        let newton_tol = self.opts.newton_fraction * self.opts.tolerance * self.size;
        // Predictor: constant velocity, q = q_n + h v_n. Measured on the 4×4 Miura-ori slope
        // (10 s): 875 tangents and 13.7 s against 1547 and 22.9 s with constant acceleration
        // (q̈_{n+1} = q̈_n), whose accelerations carry the facets' vibration; the falling plate
        // is indifferent (2088 against 1811 iterations, the same time). (2026-12-23: a weight
        // of the acceleration term fitted to the last step took 13% fewer iterations on the
        // falling plate and 3–10% more tangents on the Miura-ori slopes, and up to 75% more with
        // a rule that used it only where it fitted well: not kept.)
        let base: Vec<f64> = (0..n)
            .map(|i| s.q[i] + h * s.v[i] + h * h * (0.5 - c.beta) * s.alg[i])
            .collect();
        let mut q: Vec<f64> = (0..n).map(|i| s.q[i] + h * s.v[i]).collect();
        // A predictor that steps over a barrier the energy cannot see (a crease folding
        // through its facets' contact) is not taken: Newton starts from q_n.
        if sys.admissible(&s.q, &q).is_err() {
            q.copy_from_slice(&s.q);
        }
        let mut alg = vec![0.0; n];
        let mut v = vec![0.0; n];
        let mut acc = vec![0.0; n];
        let kin = |q: &[f64], alg: &mut [f64], v: &mut [f64], acc: &mut [f64]| {
            for i in 0..n {
                alg[i] = (q[i] - base[i]) / (c.beta * h * h);
                v[i] = s.v[i] + h * ((1.0 - c.gamma) * s.alg[i] + c.gamma * alg[i]);
                acc[i] = ((1.0 - c.alpha_m) * alg[i] + c.alpha_m * s.alg[i] - c.alpha_f * s.acc[i])
                    / (1.0 - c.alpha_f);
            }
        };
        let stale_h = |fh: f64| (h / fh - 1.0).abs() > 0.25;
        let mut need_refresh = self.factor_at.is_empty() || stale_h(self.factor_h);
        let mut refreshed_at: Option<usize> = None;
        // The step's equations R(q) = 0 are the gradient of the incremental potential
        // Φ(q) = ½ (q − b)ᵀ(c_M M + c_C C)(q − b) + (q − b)ᵀ(M d + C e) + W(q) − (λQ + f_g)ᵀq,
        // b the displacement predictor, d and e the parts of q̈ and v that do not depend on q:
        // a backtracking line search on Φ makes Newton's method safe where one linearization
        // overshoots (the soft, strongly nonlinear folding modes of a crease pattern).
        let (cm, cc) = (c.mass_shift(h), c.damping_shift(h));
        let d: Vec<f64> = (0..n)
            .map(|i| (c.alpha_m * s.alg[i] - c.alpha_f * s.acc[i]) / (1.0 - c.alpha_f))
            .collect();
        let e: Vec<f64> = (0..n)
            .map(|i| s.v[i] + h * (1.0 - c.gamma) * s.alg[i])
            .collect();
        let mut md = vec![0.0; n];
        self.mass_rows.mul_vec(&d, &mut md);
        let mut ce = vec![0.0; n];
        self.cv(sys.pattern(), &e, &mut ce);
        let mut lin_term: Vec<f64> = (0..n).map(|i| md[i] + ce[i]).collect();
        let f_ext: Vec<f64> = {
            let ql = sys.load_vector();
            (0..n).map(|i| lam1 * ql[i] + self.gravity[i]).collect()
        };
        let mut dq = vec![0.0; n];
        // Φ of q given W(q); writes sdq = (c_M M + c_C C)(q − b), with which the inertia and
        // damping forces are M q̈ + C v = M d + C e + sdq (q̈ = d + c_M (q − b) and
        // v = e + c_C (q − b)): one product with the mass and damping matrices per trial.
        let mut phi = |this: &Self,
                       pat: &SparsePattern,
                       q: &[f64],
                       w: f64,
                       lin_term: &[f64],
                       sdq: &mut [f64]|
         -> f64 {
            for i in 0..n {
                dq[i] = q[i] - base[i];
            }
            match &this.damping {
                None => this.mass_rows.mul_vec_scaled(cm, &dq, sdq),
                Some(c) => this.mass.mul_vec_combined(cm, c, cc, pat, &dq, sdq),
            }
            let mut p = w;
            for i in 0..n {
                p += dq[i] * (0.5 * sdq[i] + lin_term[i]) - f_ext[i] * q[i];
            }
            p
        };
        let mut r_static = vec![0.0; n];
        let mut sdq = vec![0.0; n];
        let mut sdq_trial = vec![0.0; n];
        let mut cvv = vec![0.0; n];
        let mut corr = vec![0.0; n];
        let t = Instant::now();
        let (mut w, _) = sys.energy_and_residual(&q, lam1, &mut r_static);
        self.counters.residuals += 1;
        self.counters.residual += t.elapsed().as_secs_f64();
        let mut phi_q = phi(self, sys.pattern(), &q, w, &lin_term, &mut sdq);
        if debug {
            let dq: Vec<f64> = (0..n).map(|i| q[i] - s.q[i]).collect();
            let acc_max = s.acc.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            eprintln!(
                "step t {:.6} h {h:.3e}: predictor moves {:.3e} m, |acc|max {acc_max:.3e}, lambda {lam1:.4e}",
                s.t,
                sys.motion(&dq)
            );
        }
        // The stopping test of a full correction of node motion m at iteration `it` (`prev` the
        // last one's): the remaining error of a contracting iteration is about θ/(1 − θ) of the
        // last correction; without a rate yet (first iteration) the correction itself must be
        // well below the bound.
        let small_enough = |it: usize, m: f64, prev: f64, refreshed_at: Option<usize>| {
            let theta = m / prev;
            if it == 0 || refreshed_at == Some(it) && prev.is_infinite() {
                m <= 0.1 * newton_tol
            } else if theta < 1.0 {
                theta / (1.0 - theta) * m <= newton_tol
            } else {
                m <= 1e-3 * newton_tol
            }
        };
        let mut prev = f64::INFINITY;
        let mut converged = false;
        let mut p = vec![0.0; n];
        let mut grad = vec![0.0; n];
        // Quasi-Newton pairs of this step only (a restored state replays bit for bit).
        self.qn.clear();
        let mut trial = vec![0.0; n];
        let mut r_trial = vec![0.0; n];
        for it in 0..self.opts.max_iterations {
            if !phi_q.is_finite() {
                break;
            }
            if need_refresh {
                if self.refresh(sys, &q, h, lam1).is_err() {
                    break;
                }
                refreshed_at = Some(it);
                need_refresh = false;
                if self.material() {
                    // Φ's damping terms (C e and the quadratic one) are the matrix's C, which
                    // the refresh moved.
                    self.cv(sys.pattern(), &e, &mut ce);
                    for i in 0..n {
                        lin_term[i] = md[i] + ce[i];
                    }
                    phi_q = phi(self, sys.pattern(), &q, w, &lin_term, &mut sdq);
                }
            }
            self.steps.iterations += 1;
            // Material damping is not the gradient of Φ's quadratic C term: the residual has
            // f_d(q, v) where Φ has C v, and Φ gets the linear correction (f_d − C v)·(q' − q)
            // at this iterate, so that its slope along the direction is the residual's.
            let corr_slope = if self.material() {
                kin(&q, &mut alg, &mut v, &mut acc);
                self.damping_force(sys, &q, &v, &mut cvv);
                self.cv(sys.pattern(), &v, &mut corr);
                for (c, f) in corr.iter_mut().zip(&cvv) {
                    *c = f - *c;
                }
                true
            } else {
                false
            };
            // grad = R(q) = ∇Φ(q) (+ the material correction); the direction solves S p = −R.
            for i in 0..n {
                grad[i] = r_static[i] + lin_term[i] + sdq[i] - self.gravity[i];
                if corr_slope {
                    grad[i] += corr[i];
                }
                p[i] = -grad[i];
            }
            if !p.iter().all(|x| x.is_finite()) {
                break;
            }
            // The pair of the last accepted step (its step and residual change).
            self.qn.update(&grad);
            let t = Instant::now();
            let solver = &mut self.solver;
            let ok = self.qn.apply(&mut p, |v| solver.solve_in_place(v));
            self.counters.solves += 1;
            self.counters.solve += t.elapsed().as_secs_f64();
            if ok.is_err() {
                break;
            }
            let slope = dot(&grad, &p);
            if slope.is_nan() || slope >= 0.0 {
                // Not a descent direction: the kept matrix is not positive definite here.
                if refreshed_at == Some(it) {
                    break;
                }
                need_refresh = true;
                continue;
            }
            // A full correction that already meets the stopping test is taken without
            // evaluating the residual at its end, which only the line search would read: one
            // residual less per step.
            let m_full = sys.motion(&p);
            if small_enough(it, m_full, prev, refreshed_at) {
                for i in 0..n {
                    trial[i] = q[i] + p[i];
                }
                if sys.admissible(&q, &trial).is_ok() {
                    std::mem::swap(&mut q, &mut trial);
                    converged = true;
                    break;
                }
            }
            // Backtracking on Φ (Armijo), with a rounding allowance.
            let slack = 1e-13 * (phi_q.abs() + w.abs());
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..12 {
                for i in 0..n {
                    trial[i] = q[i] + alpha * p[i];
                }
                if sys.admissible(&q, &trial).is_err() {
                    alpha *= 0.5;
                    continue;
                }
                let t = Instant::now();
                let (w_t, _) = sys.energy_and_residual(&trial, lam1, &mut r_trial);
                self.counters.residuals += 1;
                self.counters.residual += t.elapsed().as_secs_f64();
                let mut phi_t = phi(self, sys.pattern(), &trial, w_t, &lin_term, &mut sdq_trial);
                if corr_slope {
                    phi_t += alpha * dot(&corr, &p);
                }
                if phi_t.is_finite() && phi_t <= phi_q + 1e-4 * alpha * slope + slack {
                    std::mem::swap(&mut q, &mut trial);
                    std::mem::swap(&mut r_static, &mut r_trial);
                    std::mem::swap(&mut sdq, &mut sdq_trial);
                    self.qn.record(|i| alpha * p[i], &grad);
                    w = w_t;
                    // Φ itself at the new iterate (the next correction is zero there).
                    phi_q = if corr_slope {
                        phi_t - alpha * dot(&corr, &p)
                    } else {
                        phi_t
                    };
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                if refreshed_at == Some(it) {
                    break;
                }
                need_refresh = true;
                continue;
            }
            let m = alpha * m_full;
            let theta = m / prev;
            if debug {
                eprintln!(
                    "t {:.6} h {:.3e} it {it} m {m:.3e} alpha {alpha} theta {theta:.3} refreshed {:?}",
                    s.t, h, refreshed_at
                );
            }
            let done = alpha == 1.0 && small_enough(it, m, prev, refreshed_at);
            // Material damping: Φ is a model of the step's equations, not their potential, and
            // at rounding level the line search cuts a step whose full length is far below the
            // tolerance; that is converged too.
            let rounding = corr_slope && m / alpha <= 0.1 * newton_tol;
            if done || m == 0.0 || rounding {
                converged = true;
                break;
            }
            if alpha < 1.0 || (theta > self.opts.refresh_ratio && refreshed_at != Some(it)) {
                need_refresh = true;
            }
            prev = m;
        }
        if !converged {
            // A failure leaves the matrix of a bad iterate: rebuild at the next attempt.
            self.factor_at.clear();
            return Ok(None);
        }
        kin(&q, &mut alg, &mut v, &mut acc);
        let mut ratio = 0.0;
        if self.opts.fixed_step <= 0.0 {
            let e: Vec<f64> = (0..n)
                .map(|i| c.error_constant() * h * h * (alg[i] - s.alg[i]))
                .collect();
            ratio = sys.motion(&e) / (self.opts.tolerance * self.size);
            if ratio > 1.0 {
                return Ok(None);
            }
        }
        let q_load = sys.load_vector();
        let mut w = 0.0;
        for i in 0..n {
            let dq = q[i] - s.q[i];
            w += (0.5 * (s.lambda + lam1) * q_load[i] + self.gravity[i]) * dq;
        }
        // Damping work ∫ (Cv)·dq by the trapezoidal rule, as W_ext is: ½C(v_n + v_{n+1})·Δq.
        let e_d = if self.material() {
            let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
            self.damping_force(sys, &s.q, &s.v, &mut f0);
            self.damping_force(sys, &q, &v, &mut f1);
            (0..n)
                .map(|i| 0.5 * (f0[i] + f1[i]) * (q[i] - s.q[i]))
                .sum()
        } else if self.damping.is_some() {
            let v_sum: Vec<f64> = (0..n).map(|i| s.v[i] + v[i]).collect();
            let mut cv_sum = vec![0.0; n];
            self.cv(sys.pattern(), &v_sum, &mut cv_sum);
            (0..n).map(|i| 0.5 * cv_sum[i] * (q[i] - s.q[i])).sum()
        } else {
            0.0
        };
        Ok(Some((
            DynState {
                t: s.t + h,
                q,
                v,
                acc,
                alg,
                lambda: lam1,
                h: s.h,
                w_ext: s.w_ext + w,
                e_damping: s.e_damping + e_d,
            },
            ratio,
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_of_the_limits() {
        let c = AlphaCoefficients::from_spectral_radius(1.0);
        assert!((c.alpha_m - 0.5).abs() < 1e-15 && (c.alpha_f - 0.5).abs() < 1e-15);
        assert!((c.gamma - 0.5).abs() < 1e-15 && (c.beta - 0.25).abs() < 1e-15);
        let c = AlphaCoefficients::from_spectral_radius(0.0);
        assert!((c.alpha_m + 1.0).abs() < 1e-15 && c.alpha_f.abs() < 1e-15);
        assert!((c.gamma - 1.5).abs() < 1e-15 && (c.beta - 1.0).abs() < 1e-15);
    }
}
