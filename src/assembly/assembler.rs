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
        symmetric_product(pattern, x, y, |p| self.values[p]);
    }

    /// y = (a·self + b·other)·x in one pass over the pattern (both on it, lower triangles
    /// stored).
    pub fn mul_vec_combined(
        &self,
        a: f64,
        other: &SparseMatrix,
        b: f64,
        pattern: &SparsePattern,
        x: &[f64],
        y: &mut [f64],
    ) {
        symmetric_product(pattern, x, y, |p| a * self.values[p] + b * other.values[p]);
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

/// A symmetric matrix's nonzeros in full row storage (both halves, `u32` columns): the
/// products of a matrix with structural zeros inside the shared pattern. The consistent mass of
/// the plate is `m ⊗ I₃`: within each element it couples only equal components, so two thirds
/// of its pattern entries are zero, and a time step multiplies by it once per line-search
/// trial.
#[derive(Clone, Debug, Default)]
pub struct CompactMatrix {
    row_ptr: Vec<u32>,
    col: Vec<u32>,
    values: Vec<f64>,
}

impl CompactMatrix {
    /// The nonzeros of `a` (lower CSC on `pattern`), both halves.
    pub fn from_symmetric(pattern: &SparsePattern, a: &SparseMatrix) -> CompactMatrix {
        let n = pattern.n;
        let mut rows: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        for j in 0..n {
            for p in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let (i, v) = (pattern.row_idx[p], a.values[p]);
                if v != 0.0 {
                    rows[i].push((j as u32, v));
                    if i != j {
                        rows[j].push((i as u32, v));
                    }
                }
            }
        }
        let mut m = CompactMatrix::default();
        m.row_ptr.push(0);
        for mut r in rows {
            r.sort_by_key(|e| e.0);
            for (c, v) in r {
                m.col.push(c);
                m.values.push(v);
            }
            m.row_ptr.push(m.col.len() as u32);
        }
        m
    }

    /// Stored nonzeros.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// `y = a · A x`.
    pub fn mul_vec_scaled(&self, a: f64, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate() {
            let (lo, hi) = (self.row_ptr[i] as usize, self.row_ptr[i + 1] as usize);
            let mut acc = 0.0;
            for (c, v) in self.col[lo..hi].iter().zip(&self.values[lo..hi]) {
                acc += v * x[*c as usize];
            }
            *yi = a * acc;
        }
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        self.mul_vec_scaled(1.0, x, y);
    }
}

/// `y = A x` for the symmetric matrix whose lower-CSC value at position `p` of `pattern` is
/// `value(p)`: each column's transposed half accumulated before it is added.
#[inline(always)]
fn symmetric_product(
    pattern: &SparsePattern,
    x: &[f64],
    y: &mut [f64],
    value: impl Fn(usize) -> f64,
) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for j in 0..pattern.n {
        let xj = x[j];
        let mut yj = 0.0;
        for p in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
            let i = pattern.row_idx[p];
            let v = value(p);
            y[i] += v * xj;
            if i != j {
                yj += v * x[i];
            }
        }
        y[j] += yj;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_match_the_dense_matrix() {
        // Overlapping stencils on 5 unknowns (one fixed entry).
        let st = vec![
            vec![Some(0), Some(3), Some(1)],
            vec![Some(2), None, Some(4), Some(1)],
            vec![Some(4), Some(3)],
        ];
        let p = SparsePattern::new(5, &st);
        let fill = |seed: f64| SparseMatrix {
            values: (0..p.nnz())
                .map(|k| (seed * (k as f64 + 1.0)).sin())
                .collect(),
        };
        let (a, b) = (fill(0.7), fill(1.3));
        let x = [0.3, -1.1, 2.0, 0.5, -0.7];
        let dense = a.to_dense(&p) * 1.5 + b.to_dense(&p) * -0.25;
        let want = &dense * nalgebra::DVector::from_column_slice(&x);
        let mut y = vec![0.0; 5];
        a.mul_vec_combined(1.5, &b, -0.25, &p, &x, &mut y);
        for i in 0..5 {
            assert!(
                (y[i] - want[i]).abs() < 1e-14,
                "{i}: {} vs {}",
                y[i],
                want[i]
            );
        }
        let want_a = a.to_dense(&p) * nalgebra::DVector::from_column_slice(&x);
        a.mul_vec(&p, &x, &mut y);
        for i in 0..5 {
            assert!((y[i] - want_a[i]).abs() < 1e-14);
        }
        CompactMatrix::from_symmetric(&p, &a).mul_vec(&x, &mut y);
        for i in 0..5 {
            assert!((y[i] - want_a[i]).abs() < 1e-14);
        }
        // The compact copy without the zeros: the same products, and only the nonzeros kept.
        let mut z = a.clone();
        z.values[1] = 0.0;
        let c = CompactMatrix::from_symmetric(&p, &z);
        let dz = z.to_dense(&p);
        assert_eq!(c.nnz(), dz.iter().filter(|v| **v != 0.0).count());
        let want_z = &dz * nalgebra::DVector::from_column_slice(&x);
        c.mul_vec_scaled(-3.0, &x, &mut y);
        for i in 0..5 {
            assert!((y[i] + 3.0 * want_z[i]).abs() < 1e-14);
        }
    }
}
