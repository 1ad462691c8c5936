//! Sparse symmetric linear solver on a fixed pattern (faer 0.24).
//!
//! The symbolic Cholesky analysis (AMD ordering, elimination tree,
//! supernodes) is computed once in [`SparseSolver::new`]; every Newton
//! iteration only refactorizes numerically into preallocated storage.
//! Strategy per factorization:
//! 1. `LLᵀ` (the tangent of a stable equilibrium is positive definite);
//! 2. if that fails (indefinite tangent, e.g. past a limit point or in a
//!    rigid-mode-free but unstable state), `LDLᵀ` on the same symbolic
//!    structure (no pivoting; fails only on an exactly zero pivot);
//! 3. if that fails too, sparse `LU` with partial pivoting on the full matrix
//!    (allocates; an emergency path).
//!
//! The kind used is returned so that the caller can report it (an `LDLᵀ`
//! step means the tangent was not positive definite). Parallelism is always
//! `Par::Seq`: the crate must never spawn a thread pool.
//!
//! The fill-reducing permutation P is applied to the pattern once: the factor is of the
//! permuted pattern (`SymmetricOrdering::Identity`), and each factorization gathers the values
//! into it through a fixed map and each solve permutes the right-hand side. (Left to faer, every
//! numeric factorization permuted the whole matrix anew, structure included: 16% of the
//! factorization's time on the 8×8 Miura-ori unit, `perf`.)

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LdltRef, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

use crate::assembly::SparsePattern;

/// Which factorization the last [`SparseSolver::factorize`] produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FactorKind {
    /// Sparse Cholesky `LLᵀ` (positive definite).
    Cholesky,
    /// Sparse `LDLᵀ` without pivoting (symmetric indefinite).
    Ldlt,
    /// Sparse `LU` with partial pivoting (fallback of the fallback).
    Lu,
}

/// Linear-solver failures.
#[derive(Clone, Debug, PartialEq)]
pub enum LinearError {
    /// Symbolic analysis failed (out of memory, index overflow).
    Symbolic(String),
    /// All factorizations failed (structurally or numerically singular matrix).
    Singular(String),
    /// A solution component was NaN/∞ (numerically singular matrix).
    NonFinite,
    /// `solve` called before a successful `factorize`.
    NotFactorized,
}

impl std::fmt::Display for LinearError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}
impl std::error::Error for LinearError {}

/// Sparse symmetric solver bound to one [`SparsePattern`] (lower triangle).
pub struct SparseSolver {
    n: usize,
    /// The pattern as given (for the LU fallback).
    symbolic_a: SymbolicSparseColMat<usize>,
    /// The lower triangle of P A Pᵀ: its entry `map[k]` is entry `k` of the given pattern;
    /// row/column `inv[i]` of it is row/column `i` of A.
    symbolic_p: SymbolicSparseColMat<usize>,
    map: Vec<usize>,
    inv: Vec<usize>,
    /// Scratch: the permuted values and right-hand side.
    p_values: Vec<f64>,
    p_rhs: Vec<f64>,
    chol: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    factor_stack: MemBuffer,
    solve_stack: MemBuffer,
    state: Option<FactorKind>,
    lu: Option<Lu<usize, f64>>,
}

impl SparseSolver {
    /// Symbolic analysis of `pattern` (once).
    pub fn new(pattern: &SparsePattern) -> Result<SparseSolver, LinearError> {
        let n = pattern.n;
        let symbolic_a = SymbolicSparseColMat::new_checked(
            n,
            n,
            pattern.col_ptr.clone(),
            None,
            pattern.row_idx.clone(),
        );
        let amd = factorize_symbolic_cholesky(
            symbolic_a.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| LinearError::Symbolic(format!("{e:?}")))?;
        let inv: Vec<usize> = match amd.perm() {
            Some(p) => p.arrays().1.to_vec(),
            None => (0..n).collect(),
        };
        drop(amd);
        let (symbolic_p, map) = permuted_lower(pattern, &inv);
        // Without an ordering, faer's symbolic analysis reads the upper triangle (whatever the
        // side argument says); the numeric factorizations read the lower one.
        let upper = symbolic_p
            .as_ref()
            .transpose()
            .to_col_major()
            .map_err(|e| LinearError::Symbolic(format!("{e:?}")))?;
        let chol = factorize_symbolic_cholesky(
            upper.as_ref(),
            Side::Lower,
            SymmetricOrdering::Identity,
            Default::default(),
        )
        .map_err(|e| LinearError::Symbolic(format!("{e:?}")))?;
        let l_values = vec![0.0; chol.len_val()];
        let req = StackReq::or(
            chol.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            chol.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
        );
        let factor_stack = MemBuffer::new(req);
        let solve_stack = MemBuffer::new(chol.solve_in_place_scratch::<f64>(1, Par::Seq));
        Ok(SparseSolver {
            n,
            symbolic_a,
            p_values: vec![0.0; map.len()],
            p_rhs: vec![0.0; n],
            symbolic_p,
            map,
            inv,
            chol,
            l_values,
            factor_stack,
            solve_stack,
            state: None,
            lu: None,
        })
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.l_values.len()
    }

    /// Numeric `LLᵀ` factorization only: `true` when the matrix is positive definite (the
    /// factor is then kept for [`Self::solve_in_place`]), `false` when it is not (no factor is
    /// kept). The test of positive definiteness that the energy minimizer needs: no `LDLᵀ` or
    /// `LU` attempt follows a failure.
    pub fn factorize_llt(&mut self, values: &[f64]) -> bool {
        self.state = None;
        self.lu = None;
        // A non-finite matrix (a diverged iterate) never passes as positive definite. (With
        // finite values a successful LLᵀ is finite: |L_ij| ≤ √A_ii.)
        if !self.gather(values) {
            return false;
        }
        let a = SparseColMatRef::new(self.symbolic_p.as_ref(), &self.p_values);
        let llt = self.chol.factorize_numeric_llt::<f64>(
            &mut self.l_values,
            a,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.factor_stack),
            Default::default(),
        );
        let ok = llt.is_ok();
        if ok {
            self.state = Some(FactorKind::Cholesky);
        }
        ok
    }

    /// Numeric factorization of the matrix with lower-triangle `values`
    /// (in the pattern's CSC order). Returns the kind that succeeded.
    pub fn factorize(&mut self, values: &[f64]) -> Result<FactorKind, LinearError> {
        if self.factorize_llt(values) {
            return Ok(FactorKind::Cholesky);
        }
        let a = SparseColMatRef::new(self.symbolic_p.as_ref(), &self.p_values);
        let ldlt = self.chol.factorize_numeric_ldlt::<f64>(
            &mut self.l_values,
            a,
            Side::Lower,
            LdltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.factor_stack),
            Default::default(),
        );
        if ldlt.is_ok() {
            self.state = Some(FactorKind::Ldlt);
            return Ok(FactorKind::Ldlt);
        }
        // Emergency path: expand to the full matrix and use pivoted LU.
        let full = self.full_matrix(values);
        let sym = SymbolicLu::try_new(full.symbolic())
            .map_err(|e| LinearError::Singular(format!("LU symbolic: {e:?}")))?;
        // Global parallelism defaults to Seq without the rayon feature; set it anyway.
        faer::set_global_parallelism(Par::Seq);
        let lu = Lu::try_new_with_symbolic(sym, full.as_ref())
            .map_err(|e| LinearError::Singular(format!("LLᵀ, LDLᵀ and LU failed: {e:?}")))?;
        self.lu = Some(lu);
        self.state = Some(FactorKind::Lu);
        Ok(FactorKind::Lu)
    }

    /// The values of P A Pᵀ's lower triangle from A's; whether they are all finite.
    fn gather(&mut self, values: &[f64]) -> bool {
        assert_eq!(values.len(), self.map.len());
        // v·0 is 0 for a finite v and NaN otherwise, so the sum tells without a branch.
        let mut nonfinite = 0.0;
        for (&m, &v) in self.map.iter().zip(values) {
            self.p_values[m] = v;
            nonfinite += v * 0.0;
        }
        nonfinite == 0.0
    }

    fn full_matrix(&self, values: &[f64]) -> SparseColMat<usize, f64> {
        let sa = self.symbolic_a.as_ref();
        let mut trip = Vec::with_capacity(2 * values.len());
        for j in 0..self.n {
            let (lo, hi) = (sa.col_ptr()[j], sa.col_ptr()[j + 1]);
            for (&i, &v) in sa.row_idx()[lo..hi].iter().zip(&values[lo..hi]) {
                trip.push(faer::sparse::Triplet::new(i, j, v));
                if i != j {
                    trip.push(faer::sparse::Triplet::new(j, i, v));
                }
            }
        }
        SparseColMat::try_new_from_triplets(self.n, self.n, &trip).expect("valid triplets")
    }

    /// Solves `A x = b` in place (`rhs` holds `b` on entry, `x` on exit).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearError> {
        assert_eq!(rhs.len(), self.n);
        let kind = self.state.ok_or(LinearError::NotFactorized)?;
        if kind == FactorKind::Lu {
            // The LU is of A itself, unpermuted.
            let mat = MatMut::from_column_major_slice_mut(rhs, self.n, 1);
            self.lu
                .as_ref()
                .unwrap()
                .solve_in_place_with_conj(Conj::No, mat);
        } else {
            for (&i, &b) in self.inv.iter().zip(rhs.iter()) {
                self.p_rhs[i] = b;
            }
            let mat = MatMut::from_column_major_slice_mut(&mut self.p_rhs, self.n, 1);
            let stack = MemStack::new(&mut self.solve_stack);
            if kind == FactorKind::Cholesky {
                LltRef::new(&self.chol, &self.l_values).solve_in_place_with_conj(
                    Conj::No,
                    mat,
                    Par::Seq,
                    stack,
                );
            } else {
                LdltRef::new(&self.chol, &self.l_values).solve_in_place_with_conj(
                    Conj::No,
                    mat,
                    Par::Seq,
                    stack,
                );
            }
            for (&i, x) in self.inv.iter().zip(rhs.iter_mut()) {
                *x = self.p_rhs[i];
            }
        }
        if rhs.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(LinearError::NonFinite)
        }
    }
}

/// The lower triangle of P A Pᵀ (row/column `inv[i]` of it row/column `i` of A) for the
/// lower-triangle `pattern` of A, rows sorted in each column, and where each of A's entries
/// goes in it.
fn permuted_lower(
    pattern: &SparsePattern,
    inv: &[usize],
) -> (SymbolicSparseColMat<usize>, Vec<usize>) {
    let n = pattern.n;
    let nnz = pattern.row_idx.len();
    // (new column, new row, old entry) per entry, in the lower triangle.
    let mut entries: Vec<(usize, usize, usize)> = Vec::with_capacity(nnz);
    for j in 0..n {
        for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
            let (a, b) = (inv[pattern.row_idx[k]], inv[j]);
            entries.push((a.min(b), a.max(b), k));
        }
    }
    entries.sort_unstable();
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx = Vec::with_capacity(nnz);
    let mut map = vec![0usize; nnz];
    for (pos, &(c, r, k)) in entries.iter().enumerate() {
        col_ptr[c + 1] += 1;
        row_idx.push(r);
        map[k] = pos;
    }
    for j in 0..n {
        col_ptr[j + 1] += col_ptr[j];
    }
    (
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        map,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tridiag(diag: f64) -> (SparsePattern, Vec<f64>) {
        // 1D Laplacian-like: stencils (i, i+1).
        let n = 5;
        let st: Vec<Vec<Option<usize>>> = (0..n - 1).map(|i| vec![Some(i), Some(i + 1)]).collect();
        let p = SparsePattern::new(n, &st);
        let mut v = vec![0.0; p.nnz()];
        for i in 0..n {
            v[p.position(i, i).unwrap()] = diag;
            if i + 1 < n {
                v[p.position(i + 1, i).unwrap()] = -1.0;
            }
        }
        (p, v)
    }

    fn check(diag: f64, expect: FactorKind) {
        let (p, v) = tridiag(diag);
        let mut s = SparseSolver::new(&p).unwrap();
        let kind = s.factorize(&v).unwrap();
        assert_eq!(kind, expect);
        let x0: Vec<f64> = (0..5).map(|i| 1.0 + i as f64).collect();
        let m = crate::assembly::SparseMatrix { values: v };
        let mut b = vec![0.0; 5];
        m.mul_vec(&p, &x0, &mut b);
        s.solve_in_place(&mut b).unwrap();
        for i in 0..5 {
            assert!((b[i] - x0[i]).abs() < 1e-10, "{b:?}");
        }
    }

    #[test]
    fn cholesky_spd() {
        check(2.5, FactorKind::Cholesky);
    }

    #[test]
    fn llt_only_test_of_positive_definiteness() {
        let (p, v) = tridiag(2.5);
        let mut s = SparseSolver::new(&p).unwrap();
        assert!(s.factorize_llt(&v));
        let mut b = vec![1.0; 5];
        s.solve_in_place(&mut b).unwrap();
        let (_, w) = tridiag(0.5);
        assert!(!s.factorize_llt(&w));
        // No factor is kept after a failure.
        assert_eq!(s.solve_in_place(&mut b), Err(LinearError::NotFactorized));
        // Nor does a non-finite matrix pass, wherever the entry sits.
        for k in 0..v.len() {
            for bad in [f64::NAN, f64::INFINITY] {
                let mut u = v.clone();
                u[k] = bad;
                assert!(!s.factorize_llt(&u), "entry {k} = {bad}");
            }
        }
        assert!(s.factorize_llt(&v));
    }

    /// A 30 × 30 grid Laplacian with a varying diagonal (shifted by `shift`): AMD permutes it,
    /// so the solve goes through the permuted pattern and right-hand side.
    fn grid(shift: f64) -> (SparsePattern, Vec<f64>) {
        let m = 30;
        let n = m * m;
        let mut st: Vec<Vec<Option<usize>>> = Vec::new();
        for i in 0..m {
            for j in 0..m {
                let a = i * m + j;
                if j + 1 < m {
                    st.push(vec![Some(a), Some(a + 1)]);
                }
                if i + 1 < m {
                    st.push(vec![Some(a), Some(a + m)]);
                }
            }
        }
        let p = SparsePattern::new(n, &st);
        let mut v = vec![0.0; p.nnz()];
        for a in 0..n {
            v[p.position(a, a).unwrap()] = 4.0 + shift + 0.01 * (a % 7) as f64;
            for b in [a + 1, a + m] {
                if let Some(k) = p.position(b, a) {
                    v[k] = -1.0 - 0.001 * (b % 5) as f64;
                }
            }
        }
        (p, v)
    }

    #[test]
    fn permuted_factor_solves_the_given_system() {
        for (shift, kind) in [(0.5, FactorKind::Cholesky), (-3.0, FactorKind::Ldlt)] {
            let (p, v) = grid(shift);
            let mut s = SparseSolver::new(&p).unwrap();
            assert!(
                s.inv.iter().enumerate().any(|(i, &k)| i != k),
                "AMD permutes"
            );
            assert_eq!(s.factorize(&v).unwrap(), kind);
            let x0: Vec<f64> = (0..p.n).map(|i| (0.37 * i as f64).sin()).collect();
            let m = crate::assembly::SparseMatrix { values: v };
            let mut b = vec![0.0; p.n];
            m.mul_vec(&p, &x0, &mut b);
            s.solve_in_place(&mut b).unwrap();
            let err = b
                .iter()
                .zip(&x0)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-10, "shift {shift}: error {err:e}");
        }
    }

    #[test]
    fn ldlt_indefinite() {
        // diag 0.5: eigenvalues 0.5 − 2cos(kπ/6) include negatives, pivots nonzero.
        check(0.5, FactorKind::Ldlt);
    }
}
