//! Linear and nonlinear static solvers.
//!
//! * [`linear`]: faer sparse Cholesky (symbolic once, numeric per iteration)
//!   with LDLᵀ and LU fallbacks, always sequential (`Par::Seq`).
//! * [`newton`]: Newton–Raphson with backtracking line search and typed errors.
//! * [`path`]: adaptive load stepping `λ ∈ [0, 1]`.
//! * [`minimize`]: stable equilibria as minima of the potential (force or displacement control).
//! * [`dynamics`]: generalized-α time integration (adaptive steps, kept factor, energies).
//! * [`quasi_newton`]: limited-memory BFGS corrections of a kept factor.
//! * [`timing`]: per-iteration timing counters.

pub mod dynamics;
pub mod linear;
pub mod minimize;
pub mod newton;
pub mod path;
pub mod quasi_newton;
pub mod timing;

pub use linear::{FactorKind, LinearError, SparseSolver};
pub use newton::{newton_solve, NewtonOptions, NewtonReport, NonlinearSystem, SolveError};
pub use path::{solve_path, PathError, PathOptions, PathReport, StepRecord};
pub use timing::{Counters, IterationTiming, Timings};
