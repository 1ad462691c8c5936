//! Plain timing counters (std::time::Instant), one record per Newton iteration.

use std::time::Duration;

/// Wall time of the phases of one Newton iteration.
#[derive(Clone, Copy, Debug, Default)]
pub struct IterationTiming {
    /// Residual + tangent assembly.
    pub assembly: Duration,
    /// Numeric factorization (including failed attempts and fallbacks).
    pub factorization: Duration,
    /// Triangular solves.
    pub solve: Duration,
    /// Residual-only evaluations of the line search.
    pub line_search: Duration,
}

/// Accumulated per-iteration records.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    /// One entry per Newton iteration, in order.
    pub iterations: Vec<IterationTiming>,
}

impl Timings {
    /// Appends the records of `other`.
    pub fn extend(&mut self, other: &Timings) {
        self.iterations.extend_from_slice(&other.iterations);
    }

    /// Median of a phase over all iterations, in seconds.
    pub fn median(&self, phase: impl Fn(&IterationTiming) -> Duration) -> f64 {
        let mut v: Vec<f64> = self
            .iterations
            .iter()
            .map(|t| phase(t).as_secs_f64())
            .collect();
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v[v.len() / 2]
    }

    /// Total of all phases, in seconds.
    pub fn total(&self) -> f64 {
        self.iterations
            .iter()
            .map(|t| (t.assembly + t.factorization + t.solve + t.line_search).as_secs_f64())
            .sum()
    }
}

/// Work counters of the energy minimizer and the continuation driver: how many of each costly
/// operation ran and the wall time they took, so that a bench can print where the time goes
/// beside the floor (one tangent assembly and one factorization per increment).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Tangent assemblies (each with its residual).
    pub tangents: usize,
    /// Numeric factorizations (LLᵀ attempts, failed ones included).
    pub factorizations: usize,
    /// Residual evaluations without a tangent (with the energy where a line search needs it).
    pub residuals: usize,
    /// Triangular solves with a kept factor.
    pub solves: usize,
    /// Time in tangent assembly (s).
    pub assembly: f64,
    /// Time in factorization (s).
    pub factorization: f64,
    /// Time in triangular solves (s).
    pub solve: f64,
    /// Time in residual evaluations (s).
    pub residual: f64,
    /// Assemblies of a state-dependent damping matrix (material damping; their time is in
    /// `assembly`).
    pub damping_assemblies: usize,
}

impl Counters {
    /// The work done since `earlier` (counters of the same solver, taken before).
    pub fn since(&self, earlier: &Counters) -> Counters {
        Counters {
            tangents: self.tangents - earlier.tangents,
            factorizations: self.factorizations - earlier.factorizations,
            residuals: self.residuals - earlier.residuals,
            solves: self.solves - earlier.solves,
            assembly: self.assembly - earlier.assembly,
            factorization: self.factorization - earlier.factorization,
            solve: self.solve - earlier.solve,
            residual: self.residual - earlier.residual,
            damping_assemblies: self.damping_assemblies - earlier.damping_assemblies,
        }
    }
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        self.tangents += o.tangents;
        self.factorizations += o.factorizations;
        self.residuals += o.residuals;
        self.solves += o.solves;
        self.assembly += o.assembly;
        self.factorization += o.factorization;
        self.solve += o.solve;
        self.damping_assemblies += o.damping_assemblies;
        self.residual += o.residual;
    }
}
