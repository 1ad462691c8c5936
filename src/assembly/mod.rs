//! Sparse assembly with a pattern computed once.
//!
//! * [`pattern`]: lower-triangular CSC pattern of the reduced (free-unknown)
//!   matrix from element index lists and extra stencils, plus scatter maps
//!   `local (i, j) → position in the value array`.
//! * [`assembler`]: refills values in place each Newton iteration
//!   (no allocation), assembles reduced vectors.

pub mod assembler;
pub mod pattern;

pub use assembler::{CompactMatrix, SparseMatrix};
pub use pattern::{SparsePattern, StencilId};
