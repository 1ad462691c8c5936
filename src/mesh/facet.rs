//! One flat parallelogram facet meshed into `nx × ny` parallelogram elements.
//!
//! ```text
//!   origin + B ─────────────── origin + A + B
//!        /  j = ny                  /
//!       /   node (i, j) = j·(nx+1) + i
//!      /                          /
//!   origin ──────────────────── origin + A      (edge 0, j = 0)
//! ```
//! Element `(i, j)` (index `j·nx + i`) has nodes `[(i,j), (i+1,j), (i+1,j+1), (i,j+1)]`,
//! so its local edge A is `A/nx` and B is `B/ny`: every element of the facet
//! has the facet's skew angle, and the element's edge numbering
//! (0: η = 0, 1: ξ = 1, 2: η = 1, 3: ξ = 0) matches the facet's.

use nalgebra::Vector3;

/// Plain-data facet description: a parallelogram `origin + s·A + t·B`, `s, t ∈ [0, 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Facet {
    /// Corner 0 (m).
    pub origin: Vector3<f64>,
    /// Edge vector A (corner 0 → corner 1).
    pub a: Vector3<f64>,
    /// Edge vector B (corner 0 → corner 3).
    pub b: Vector3<f64>,
    /// Elements along A.
    pub nx: usize,
    /// Elements along B.
    pub ny: usize,
    /// Node spacing along A and B: `1.0` = uniform; `p > 1` = symmetric power
    /// grading towards both ends of each edge (see [`grading_fractions`]),
    /// which refines all four corners (e.g. the singular obtuse corners of a
    /// simply supported skew plate). Every element stays a parallelogram
    /// with the facet's angle, only its edge lengths vary.
    pub grading: f64,
    /// Per direction (A, B): where a grading `p > 1` refines the edge.
    pub refine: [Refine; 2],
}

/// Where the node spacing of a graded facet direction is refined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refine {
    /// Uniform in this direction whatever the grading.
    Uniform,
    /// Symmetric: towards both ends.
    Both,
    /// Towards the start (s = 0): `s(t) = t^p`.
    Start,
    /// Towards the end (s = 1): `s(t) = 1 − (1 − t)^p`.
    End,
}

/// Node fractions `0 = s_0 < … < s_n = 1` of an edge with `n` elements, grading `p` refined as
/// `refine` says (`p = 1` or [`Refine::Uniform`]: the uniform `i/n`, bit for bit).
///
/// # Panics
/// If `n = 0`, or `p < 1` for a graded direction (the spacing would coarsen towards the refined
/// end; not needed).
pub fn fractions(n: usize, p: f64, refine: Refine) -> Vec<f64> {
    assert!(n > 0, "need at least one element");
    assert!(
        refine == Refine::Uniform || p >= 1.0,
        "grading exponent must be >= 1, got {p}"
    );
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            match refine {
                _ if p == 1.0 => t,
                Refine::Uniform => t,
                Refine::Both if 2 * i <= n => 0.5 * (2.0 * t).powf(p),
                Refine::Both => 1.0 - 0.5 * (2.0 * (1.0 - t)).powf(p),
                Refine::Start => t.powf(p),
                Refine::End => 1.0 - (1.0 - t).powf(p),
            }
        })
        .collect()
}

/// Symmetric grading towards both ends of an edge: `s(t) = (2t)^p / 2` for `t = i/n ≤ ½`,
/// mirrored for `t > ½` ([`fractions`] with [`Refine::Both`]).
///
/// # Panics
/// If `p < 1` or `n = 0`.
pub fn grading_fractions(n: usize, p: f64) -> Vec<f64> {
    fractions(n, p, Refine::Both)
}

/// Nodes and elements of one facet with their flat reference coordinates.
#[derive(Clone, Debug)]
pub struct FacetMesh {
    /// The facet this mesh was built from.
    pub facet: Facet,
    /// Reference node positions, index `j·(nx+1) + i`.
    pub positions: Vec<Vector3<f64>>,
    /// Element connectivity (local node indices), index `j·nx + i`.
    pub elements: Vec<[usize; 4]>,
    /// Unit edge directions `Â`, `B̂` (= the reference `r_x`, `r_y` at every node).
    pub a_hat: Vector3<f64>,
    /// See [`Self::a_hat`].
    pub b_hat: Vector3<f64>,
}

impl FacetMesh {
    /// Meshes `facet`.
    ///
    /// # Panics
    /// If `nx` or `ny` is zero or the edges are degenerate/parallel.
    pub fn new(facet: &Facet) -> FacetMesh {
        assert!(
            facet.nx > 0 && facet.ny > 0,
            "facet needs at least one element per direction"
        );
        let (la, lb) = (facet.a.norm(), facet.b.norm());
        assert!(
            la > 0.0 && lb > 0.0,
            "facet edges must have positive length"
        );
        assert!(
            facet.a.cross(&facet.b).norm() > 1e-12 * la * lb,
            "facet edges are parallel"
        );
        let (nx, ny) = (facet.nx, facet.ny);
        let (sx, sy) = (
            fractions(nx, facet.grading, facet.refine[0]),
            fractions(ny, facet.grading, facet.refine[1]),
        );
        let mut positions = Vec::with_capacity((nx + 1) * (ny + 1));
        for &t in &sy {
            for &s in &sx {
                positions.push(facet.origin + facet.a * s + facet.b * t);
            }
        }
        let mut elements = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let n = |i: usize, j: usize| j * (nx + 1) + i;
                elements.push([n(i, j), n(i + 1, j), n(i + 1, j + 1), n(i, j + 1)]);
            }
        }
        FacetMesh {
            facet: facet.clone(),
            positions,
            elements,
            a_hat: facet.a / la,
            b_hat: facet.b / lb,
        }
    }

    /// Number of nodes `(nx+1)(ny+1)`.
    pub fn num_nodes(&self) -> usize {
        self.positions.len()
    }

    /// Local node index of grid point `(i, j)`.
    pub fn node(&self, i: usize, j: usize) -> usize {
        assert!(i <= self.facet.nx && j <= self.facet.ny);
        j * (self.facet.nx + 1) + i
    }

    /// Local node indices on facet edge `edge` (0: j = 0, 1: i = nx, 2: j = ny,
    /// 3: i = 0), ordered by increasing `i` (edges 0, 2) or `j` (edges 1, 3).
    pub fn edge_nodes(&self, edge: usize) -> Vec<usize> {
        let (nx, ny) = (self.facet.nx, self.facet.ny);
        match edge {
            0 => (0..=nx).map(|i| self.node(i, 0)).collect(),
            1 => (0..=ny).map(|j| self.node(nx, j)).collect(),
            2 => (0..=nx).map(|i| self.node(i, ny)).collect(),
            3 => (0..=ny).map(|j| self.node(0, j)).collect(),
            _ => panic!("edge index must be 0..4, got {edge}"),
        }
    }

    /// Elements adjacent to facet edge `edge` with the element-local edge index
    /// (equal to `edge`, since elements are aligned with the facet).
    pub fn edge_elements(&self, edge: usize) -> Vec<(usize, usize)> {
        let (nx, ny) = (self.facet.nx, self.facet.ny);
        let ids: Vec<usize> = match edge {
            0 => (0..nx).collect(),
            1 => (0..ny).map(|j| j * nx + nx - 1).collect(),
            2 => (0..nx).map(|i| (ny - 1) * nx + i).collect(),
            3 => (0..ny).map(|j| j * nx).collect(),
            _ => panic!("edge index must be 0..4, got {edge}"),
        };
        ids.into_iter().map(|e| (e, edge)).collect()
    }

    /// Local node at corner `corner` (0: origin, 1: origin + A, 2: origin + A + B, 3: origin + B).
    pub fn corner_node(&self, corner: usize) -> usize {
        let (nx, ny) = (self.facet.nx, self.facet.ny);
        match corner {
            0 => self.node(0, 0),
            1 => self.node(nx, 0),
            2 => self.node(nx, ny),
            3 => self.node(0, ny),
            _ => panic!("corner index must be 0..4, got {corner}"),
        }
    }

    /// Unit tangent of facet edge `edge` (Â for edges 0, 2; B̂ for 1, 3) and the
    /// coordinate kind of the along-edge gradient (1 = r_x, 2 = r_y) and of the
    /// cross-edge gradient.
    pub fn edge_tangent(&self, edge: usize) -> (Vector3<f64>, usize, usize) {
        match edge {
            0 | 2 => (self.a_hat, 1, 2),
            1 | 3 => (self.b_hat, 2, 1),
            _ => panic!("edge index must be 0..4, got {edge}"),
        }
    }

    /// Reference direction of the cross-edge gradient of edge `edge` (B̂ on edges 0, 2; Â on
    /// 1, 3).
    pub fn cross_edge_hat(&self, edge: usize) -> Vector3<f64> {
        if self.edge_tangent(edge).2 == 1 {
            self.a_hat
        } else {
            self.b_hat
        }
    }

    /// Whether edge `edge` is perpendicular to the facet's other side (the cross-edge gradient
    /// has no part along the edge), as on a rectangular facet.
    pub fn edge_is_square(&self, edge: usize) -> bool {
        self.cross_edge_hat(edge)
            .dot(&self.edge_tangent(edge).0)
            .abs()
            <= 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sided_fractions_refine_the_chosen_end() {
        let s = fractions(4, 2.0, Refine::Start);
        assert_eq!(s, vec![0.0, 1.0 / 16.0, 0.25, 9.0 / 16.0, 1.0]);
        let e = fractions(4, 2.0, Refine::End);
        for (a, b) in e.iter().zip(s.iter().rev()) {
            assert!((a - (1.0 - b)).abs() < 1e-15);
        }
        assert_eq!(
            fractions(4, 3.0, Refine::Uniform),
            grading_fractions(4, 1.0)
        );
        assert_eq!(fractions(5, 1.0, Refine::Start), grading_fractions(5, 1.0));
    }
}
