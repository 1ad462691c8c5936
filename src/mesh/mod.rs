//! Structured meshing of flat parallelogram facets and the DOF map.
//!
//! # Coordinate slots
//!
//! Every facet owns its own nodes (facets never merge nodes geometrically;
//! crease couples are joined through the DOF map instead). The model's full
//! coordinate vector `q` has one *slot* per (facet node, coordinate):
//! `slot = 9·global_node + 3·kind + component`, `kind` 0 = r, 1 = r_x, 2 = r_y,
//! the same per-node ordering as the element (see [`crate::element`]).
//! `global_node = node_offset[facet] + local_node`.
//!
//! * [`facet`]: one parallelogram facet split into `nx × ny` elements.
//! * [`mesh`](self::mesh): several facets, node look-ups.
//! * [`dofmap`]: free / fixed / shared slots → global unknowns (elimination).

pub mod dofmap;
pub mod facet;
#[allow(clippy::module_inception)]
pub mod mesh;

pub use dofmap::{DofMap, DofMapBuilder};
pub use facet::{fractions, grading_fractions, Facet, FacetMesh, Refine};
pub use mesh::{slot, Mesh};
