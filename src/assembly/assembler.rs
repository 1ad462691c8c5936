//! A symmetric sparse matrix (lower CSC) whose values are refilled in place.

use super::pattern::{SparsePattern, StencilId};

/// Values on a shared [`SparsePattern`]; the pattern is owned by the caller
/// (tangent and mass share one).
#[derive(Clone, Debug)]
pub struct SparseMatrix {
    /// Lower-triangle values in the pattern's CSC order.
    pub values: Vec<f64>,
}

impl SparseMatrix {
    /// Zero matrix on `pattern`.
    pub fn zeros(pattern: &SparsePattern) -> SparseMatrix {
        SparseMatrix {
            values: vec![0.0; pattern.nnz()],
        }
    }

    /// Sets all values to zero (start of an assembly pass; no allocation).
    pub fn clear(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds a symmetric local matrix (row- or column-major) of stencil `id`.
    #[inline]
    pub fn add(&mut self, pattern: &SparsePattern, id: StencilId, local: &[f64]) {
        pattern.scatter_add(id, local, &mut self.values);
    }

    /// `y = A x` using the symmetric lower storage.
    pub fn mul_vec(&self, pattern: &SparsePattern, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..pattern.n {
            for p in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let i = pattern.row_idx[p];
                let a = self.values[p];
                y[i] += a * x[j];
                if i != j {
                    y[j] += a * x[i];
                }
            }
        }
    }

    /// Dense symmetric copy (for small eigenproblems and tests).
    pub fn to_dense(&self, pattern: &SparsePattern) -> nalgebra::DMatrix<f64> {
        let mut d = nalgebra::DMatrix::zeros(pattern.n, pattern.n);
        for j in 0..pattern.n {
            for p in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let i = pattern.row_idx[p];
                d[(i, j)] = self.values[p];
                d[(j, i)] = self.values[p];
            }
        }
        d
    }
}
