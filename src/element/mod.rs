//! Dufva–Shabana ANCF thin plate element (Dufva & Shabana 2005, Proc. IMechE K
//! 219:345–355), generalised to parallelogram elements.
//!
//! # Geometry, nodes and DOF ordering
//!
//! ```text
//!            η
//!            ^
//!   node 4   |             node 3
//!   (0,1)    o---------------o (1,1)
//!           /      edge 2   /
//!   edge 3 / B             / edge 1
//!         /  α            /
//!        o---------------o ---> ξ
//!   node 1 (0,0)  A     node 2 (1,0)
//!               edge 0
//! ```
//!
//! Material coordinates are *oblique* arc-length coordinates `x = a ξ` along
//! edge `A` (node 1 → 2) and `y = b η` along edge `B` (node 1 → 4), with
//! `a = |A|`, `b = |B|` and `α` the angle between `A` and `B`.
//!
//! Each node carries 9 coordinates `[r (3), r_x (3), r_y (3)]`, where
//! `r_x = ∂r/∂x` at fixed `y` and `r_y = ∂r/∂y` at fixed `x`. The element
//! vector is `e = [node1, node2, node3, node4] ∈ R³⁶`, i.e. entry
//! `9·node + 3·kind + component` (kind 0 = r, 1 = r_x, 2 = r_y). In a flat
//! stress-free reference `r_x = Â`, `r_y = B̂` (unit, generally non-orthogonal).
//!
//! * [`shape`]: the 12-term incomplete bicubic (Adini) interpolation.
//! * [`quadrature`]: Gauss–Legendre rules on `[0,1]`.
//! * [`plate`]: strain energy, elastic force, exact tangent, mass, loads, stresses.

mod lanes;
pub mod plate;
pub mod quadrature;
pub mod shape;

pub use plate::{
    flat_reference, Curvature, Mat36, PlateMaterial, PlateScratch, Quadrature, ThinPlate, Vec36,
};
pub use quadrature::gauss_legendre_01;
pub use shape::{ShapeDerivatives, ShapeFunctions};
