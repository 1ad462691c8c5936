//! Lower-triangular CSC pattern with per-stencil scatter maps.
//!
//! A *stencil* is a list of global unknown indices (`None` = eliminated
//! coordinate) whose dense `n×n` local matrix is added to the global one:
//! a plate element (36 entries, [`crate::mesh::DofMap::element_dofs`]) or
//! later a 12-DOF crease spring. Only the lower triangle (row ≥ col) is stored,
//! which is what the symmetric Cholesky / LDLᵀ factorizations read.
//!
//! The scatter map of a stencil stores, for each local pair `(i, j)` with both
//! unknowns free and `g_i ≥ g_j`, the position in the CSC value array. Pairs
//! with `g_i < g_j` are skipped because their transpose `(j, i)` carries the
//! same value for a symmetric local matrix; pairs with `g_i == g_j` (possible
//! when a stencil holds a shared unknown twice) all add to the diagonal, which
//! is exactly `Σ_{i,j: g_i = g_j = g} K_ij` of `PᵀKP`.

/// Handle of a registered stencil.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StencilId(pub usize);

/// Sentinel for "this local entry is not stored".
const SKIP: u32 = u32::MAX;

/// CSC lower-triangular pattern plus scatter maps.
#[derive(Clone, Debug)]
pub struct SparsePattern {
    /// Matrix dimension (number of free unknowns).
    pub n: usize,
    /// CSC column pointers (length n + 1).
    pub col_ptr: Vec<usize>,
    /// CSC row indices, sorted within each column, all ≥ the column.
    pub row_idx: Vec<usize>,
    /// Per stencil: (size, offset into `scatter`).
    stencils: Vec<(usize, usize)>,
    /// Flattened row-major `size×size` position tables of all stencils.
    scatter: Vec<u32>,
}

impl SparsePattern {
    /// Builds the pattern from stencils (each a list of optional global indices).
    /// The diagonal is always present so that factorizations see every unknown.
    pub fn new<S: AsRef<[Option<usize>]>>(n: usize, stencils: &[S]) -> SparsePattern {
        // Per column collect rows, then sort + dedup: O(nnz log) once.
        let mut cols: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
        for st in stencils {
            let st = st.as_ref();
            for gi in st.iter().flatten() {
                for gj in st.iter().flatten() {
                    if gi >= gj {
                        cols[*gj].push(*gi);
                    }
                }
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for c in cols.iter_mut() {
            c.sort_unstable();
            c.dedup();
            row_idx.extend_from_slice(c);
            col_ptr.push(row_idx.len());
        }
        assert!(
            row_idx.len() < SKIP as usize,
            "pattern too large for u32 scatter maps"
        );
        let mut p = SparsePattern {
            n,
            col_ptr,
            row_idx,
            stencils: Vec::new(),
            scatter: Vec::new(),
        };
        for st in stencils {
            p.register(st.as_ref());
        }
        p
    }

    /// Position of entry `(row, col)` (`row ≥ col`) in the value array.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (lo, hi) = (self.col_ptr[col], self.col_ptr[col + 1]);
        self.row_idx[lo..hi]
            .binary_search(&row)
            .ok()
            .map(|k| lo + k)
    }

    /// Registers a stencil whose entries are all inside the pattern (e.g. the
    /// ones passed to [`Self::new`], in order; they are registered automatically
    /// with ids `0..stencils.len()`).
    ///
    /// # Panics
    /// If an entry is outside the pattern: extra stencils must be passed to
    /// [`Self::new`] so that the symbolic factorization sees them.
    pub fn register(&mut self, st: &[Option<usize>]) -> StencilId {
        let m = st.len();
        let off = self.scatter.len();
        for i in 0..m {
            for j in 0..m {
                let pos = match (st[i], st[j]) {
                    (Some(gi), Some(gj)) if gi >= gj => self
                        .position(gi, gj)
                        .expect("stencil entry outside the sparse pattern")
                        as u32,
                    _ => SKIP,
                };
                self.scatter.push(pos);
            }
        }
        self.stencils.push((m, off));
        StencilId(self.stencils.len() - 1)
    }

    /// Number of stored (lower) entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Number of registered stencils.
    pub fn num_stencils(&self) -> usize {
        self.stencils.len()
    }

    /// Adds the dense row-major `m×m` local matrix `local` of stencil `id` into `values`.
    #[inline]
    pub fn scatter_add(&self, id: StencilId, local: &[f64], values: &mut [f64]) {
        let (m, off) = self.stencils[id.0];
        debug_assert_eq!(local.len(), m * m);
        let map = &self.scatter[off..off + m * m];
        for (k, &pos) in map.iter().enumerate() {
            if pos != SKIP {
                values[pos as usize] += local[k];
            }
        }
    }

    /// Same as [`Self::scatter_add`] for a column-major local matrix (nalgebra
    /// storage); valid because the local matrix is symmetric.
    #[inline]
    pub fn scatter_add_symmetric(
        &self,
        id: StencilId,
        local_col_major: &[f64],
        values: &mut [f64],
    ) {
        self.scatter_add(id, local_col_major, values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_and_scatter() {
        // Two overlapping 2-DOF stencils on 3 unknowns, one with a fixed entry.
        let st = vec![vec![Some(0), Some(1)], vec![Some(2), None, Some(1)]];
        let p = SparsePattern::new(3, &st);
        assert_eq!(p.col_ptr, vec![0, 2, 4, 5]);
        assert_eq!(p.row_idx, vec![0, 1, 1, 2, 2]);
        let mut v = vec![0.0; p.nnz()];
        p.scatter_add(StencilId(0), &[1.0, 2.0, 2.0, 3.0], &mut v);
        p.scatter_add(
            StencilId(1),
            &[4.0, 0.0, 5.0, 0.0, 0.0, 0.0, 5.0, 0.0, 6.0],
            &mut v,
        );
        assert_eq!(v, vec![1.0, 2.0, 9.0, 5.0, 4.0]);
    }
}
