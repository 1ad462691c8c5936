//! A multi-facet mesh: facets with their own nodes, global node numbering
//! and node look-ups.

use nalgebra::Vector3;

use super::facet::{Facet, FacetMesh};
use crate::element::Vec36;

/// Slot index of coordinate `coord` (0..9: `3·kind + component`) of global node `node`.
#[inline]
pub fn slot(node: usize, coord: usize) -> usize {
    debug_assert!(coord < 9);
    9 * node + coord
}

/// Several meshed facets with a global node numbering (facet-major).
#[derive(Clone, Debug)]
pub struct Mesh {
    /// The meshed facets.
    pub facets: Vec<FacetMesh>,
    /// Global index of each facet's first node.
    pub node_offset: Vec<usize>,
    /// Total number of nodes.
    pub num_nodes: usize,
}

/// One element of the mesh: facet, facet-local element index, the 4 global nodes.
#[derive(Clone, Copy, Debug)]
pub struct MeshElement {
    /// Facet index.
    pub facet: usize,
    /// Element index inside the facet.
    pub local: usize,
    /// Global node indices (element order 1–4).
    pub nodes: [usize; 4],
}

impl Mesh {
    /// Meshes every facet.
    pub fn new(facets: &[Facet]) -> Mesh {
        let facets: Vec<FacetMesh> = facets.iter().map(FacetMesh::new).collect();
        let mut node_offset = Vec::with_capacity(facets.len());
        let mut n = 0;
        for f in &facets {
            node_offset.push(n);
            n += f.num_nodes();
        }
        Mesh {
            facets,
            node_offset,
            num_nodes: n,
        }
    }

    /// Number of coordinate slots `9 · num_nodes`.
    pub fn num_slots(&self) -> usize {
        9 * self.num_nodes
    }

    /// Global node index of facet-local node `local`.
    pub fn global_node(&self, facet: usize, local: usize) -> usize {
        self.node_offset[facet] + local
    }

    /// All elements in facet order.
    pub fn elements(&self) -> Vec<MeshElement> {
        let mut out = Vec::new();
        for (fi, f) in self.facets.iter().enumerate() {
            for (ei, conn) in f.elements.iter().enumerate() {
                out.push(MeshElement {
                    facet: fi,
                    local: ei,
                    nodes: conn.map(|n| self.node_offset[fi] + n),
                });
            }
        }
        out
    }

    /// Global element index of (facet, local element).
    pub fn element_index(&self, facet: usize, local: usize) -> usize {
        self.facets[..facet]
            .iter()
            .map(|f| f.elements.len())
            .sum::<usize>()
            + local
    }

    /// The 36 slot indices of an element (element DOF order).
    pub fn element_slots(&self, el: &MeshElement) -> [usize; 36] {
        let mut s = [0; 36];
        for (k, &n) in el.nodes.iter().enumerate() {
            for c in 0..9 {
                s[9 * k + c] = slot(n, c);
            }
        }
        s
    }

    /// Flat reference coordinates of all slots: `r` = node position, `r_x = Â`, `r_y = B̂`.
    pub fn reference_coordinates(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.num_slots()];
        for (fi, f) in self.facets.iter().enumerate() {
            for (ln, p) in f.positions.iter().enumerate() {
                let g = self.global_node(fi, ln);
                for c in 0..3 {
                    q[slot(g, c)] = p[c];
                    q[slot(g, 3 + c)] = f.a_hat[c];
                    q[slot(g, 6 + c)] = f.b_hat[c];
                }
            }
        }
        q
    }

    /// Element edge `(A/nx, B/ny)` and corner of element `el`, for
    /// [`crate::element::flat_reference`].
    pub fn element_geometry(&self, el: &MeshElement) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let f = &self.facets[el.facet];
        let nodes = f.elements[el.local];
        let origin = f.positions[nodes[0]];
        if f.facet.grading == 1.0 {
            (
                origin,
                f.facet.a / f.facet.nx as f64,
                f.facet.b / f.facet.ny as f64,
            )
        } else {
            // Graded facet: edge vectors of this element from its node positions.
            (
                origin,
                f.positions[nodes[1]] - origin,
                f.positions[nodes[3]] - origin,
            )
        }
    }

    /// Gathers an element vector from the full slot vector.
    pub fn gather(&self, q: &[f64], slots: &[usize; 36]) -> Vec36 {
        Vec36::from_fn(|i, _| q[slots[i]])
    }

    /// Global nodes on facet edge `edge`.
    pub fn edge_nodes(&self, facet: usize, edge: usize) -> Vec<usize> {
        self.facets[facet]
            .edge_nodes(edge)
            .into_iter()
            .map(|n| self.global_node(facet, n))
            .collect()
    }

    /// Global node at facet corner `corner`.
    pub fn corner_node(&self, facet: usize, corner: usize) -> usize {
        self.global_node(facet, self.facets[facet].corner_node(corner))
    }

    /// Facet-local and global node nearest to `p` in the reference state,
    /// with its distance: `(facet, local, global, distance)`.
    pub fn nearest_node(&self, p: &Vector3<f64>) -> (usize, usize, usize, f64) {
        let mut best = (0, 0, 0, f64::INFINITY);
        for (fi, f) in self.facets.iter().enumerate() {
            for (ln, x) in f.positions.iter().enumerate() {
                let d = (x - p).norm();
                if d < best.3 {
                    best = (fi, ln, self.global_node(fi, ln), d);
                }
            }
        }
        best
    }

    /// Reference position of a global node.
    pub fn reference_position(&self, node: usize) -> Vector3<f64> {
        let fi = match self.node_offset.binary_search(&node) {
            Ok(i) => {
                // Facets with zero nodes cannot exist (nx, ny ≥ 1), so offsets are strictly increasing.
                i
            }
            Err(i) => i - 1,
        };
        self.facets[fi].positions[node - self.node_offset[fi]]
    }
}
