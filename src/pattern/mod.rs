//! Crease patterns as data: the flat sheet's vertices, its parallelogram facets, the creases
//! (the sides two facets share) with their mountain/valley assignment, the folded rest state
//! (the stress-free reference of the flexible model) and named vertices.
//!
//! A [`Pattern`] comes from a scene (`kind = "pattern"`, inline), from a FOLD file ([`fold`]) or
//! from a generator ([`crate::rigid::sheet::sheet_pattern`]: Miura-ori sheets of m × n units, the built-in unit
//! being the sheet of 1 × 1). [`Pattern::check`] validates it and derives what the models need:
//! per facet a corner labelling c0…c3 (p0 = c0, A = c1 − c0, B = c3 − c0) such that the two
//! facets of every crease run along it the same way, the creases as (facet, edge) pairs, the
//! boundary loop for the projected area ρ. Every refusal names the facet, crease or vertex.
//!
//! Facet edges of a labelling (as in [`crate::mesh::facet`]): 0: c0→c1, 1: c1→c2, 2: c3→c2,
//! 3: c0→c3.

pub mod fold;

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt;

/// Mountain or valley fold, as drawn on the flat sheet seen from +z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Assignment {
    Mountain,
    Valley,
}

/// A crease: the side between two vertices, with its assignment on the flat sheet seen from +z.
#[derive(Clone, Debug, PartialEq)]
pub struct PatternCrease {
    pub vertices: [usize; 2],
    pub assignment: Assignment,
}

/// A crease pattern with its folded rest state.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// Flat vertex coordinates (m).
    pub flat: Vec<[f64; 2]>,
    /// Folded rest-state coordinates (m), the stress-free reference; z = 0 is the deployment
    /// plane Σ0 (ρ is the outline's area projected on it, d_e the largest distance from it).
    pub folded: Vec<[f64; 3]>,
    /// Facets: four vertices in order around a parallelogram.
    pub facets: Vec<[usize; 4]>,
    pub creases: Vec<PatternCrease>,
    /// Named vertices (besides `v<k>`, every vertex's index name).
    pub names: Vec<(String, usize)>,
}

/// The labelling of [`Pattern::label`].
struct Labelled {
    corners: Vec<[usize; 4]>,
    flip: Vec<bool>,
    creases: Vec<CreaseEdges>,
    sides: HashMap<(usize, usize), Vec<(usize, usize)>>,
    side_order: Vec<(usize, usize)>,
}

/// Why a pattern is refused.
#[derive(Clone, Debug, PartialEq)]
pub struct PatternError(pub String);

impl fmt::Display for PatternError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for PatternError {}

fn perr<T>(msg: impl Into<String>) -> Result<T, PatternError> {
    Err(PatternError(msg.into()))
}

/// A crease as the models see it: edge `ei` of facet `fi` and edge `ej` of facet `fj`, both
/// running the same way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CreaseEdges {
    pub fi: usize,
    pub ei: usize,
    pub fj: usize,
    pub ej: usize,
}

/// A validated pattern: labelled facets, creases by facet edges, the boundary loop.
#[derive(Clone, Debug)]
pub struct CheckedPattern {
    pub pattern: Pattern,
    /// Per facet its corners c0…c3 (vertex indices).
    pub corners: Vec<[usize; 4]>,
    /// Per facet: A × B points to −z of the flat sheet.
    pub flip: Vec<bool>,
    /// Per crease (in the pattern's order).
    pub creases: Vec<CreaseEdges>,
    /// Boundary loop: (facet, edge, reversed) in order.
    pub outline: Vec<(usize, usize, bool)>,
    /// Fold angle θ of each crease in the rest state (rad; π = flat).
    pub rest_angles: Vec<f64>,
}

impl CheckedPattern {
    /// The (facet, edge) of the boundary side between vertices `u` and `w`, if it is one.
    pub fn boundary_edge(&self, u: usize, w: usize) -> Option<(usize, usize)> {
        self.outline.iter().find_map(|&(facet, edge, _)| {
            let [a, b] = edge_vertices(&self.corners[facet], edge);
            (side_key(a, b) == side_key(u, w)).then_some((facet, edge))
        })
    }

    /// The first facet (lowest index) at vertex `k` and the corner index there.
    pub fn first_corner(&self, k: usize) -> (usize, usize) {
        self.corners
            .iter()
            .enumerate()
            .find_map(|(f, c)| c.iter().position(|&w| w == k).map(|corner| (f, corner)))
            .expect("every vertex of a checked pattern is a facet corner")
    }

    /// Each facet's sides A, B in the flat sheet.
    fn flat_sides(&self) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>)> + '_ {
        let f = &self.pattern.flat;
        self.corners
            .iter()
            .map(move |c| (v2(f[c[1]]) - v2(f[c[0]]), v2(f[c[3]]) - v2(f[c[0]])))
    }

    /// Total facet area of the flat sheet (m²).
    pub fn flat_area(&self) -> f64 {
        self.flat_sides()
            .map(|(a, b)| (a.x * b.y - a.y * b.x).abs())
            .sum()
    }

    /// The largest facet side (m, flat).
    pub fn largest_side(&self) -> f64 {
        self.flat_sides()
            .map(|(a, b)| a.norm().max(b.norm()))
            .fold(0.0, f64::max)
    }
}

/// The vertices of edge `e` of a labelled facet, from start to end.
pub fn edge_vertices(c: &[usize; 4], e: usize) -> [usize; 2] {
    match e {
        0 => [c[0], c[1]],
        1 => [c[1], c[2]],
        2 => [c[3], c[2]],
        _ => [c[0], c[3]],
    }
}

/// The vertex named `v<k>` of a pattern of `n` vertices.
pub fn indexed_vertex(name: &str, n: usize) -> Option<usize> {
    name.strip_prefix('v')
        .and_then(|k| k.parse::<usize>().ok())
        .filter(|k| *k < n)
}

/// A side by its two vertices, in either order: (smaller, larger).
pub fn side_key(u: usize, w: usize) -> (usize, usize) {
    (u.min(w), u.max(w))
}

/// The edge of a labelled facet on the side `key` ([`side_key`]), which must be one of its
/// sides.
fn edge_index(c: &[usize; 4], key: (usize, usize)) -> usize {
    (0..4)
        .find(|&e| {
            let [a, b] = edge_vertices(c, e);
            side_key(a, b) == key
        })
        .expect("a side of the facet")
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}
fn v2(p: [f64; 2]) -> Vector2<f64> {
    Vector2::new(p[0], p[1])
}

/// Relative tolerance of the parallelogram and congruence checks.
pub const SHAPE_TOLERANCE: f64 = 1e-9;

/// Smallest |π − θ| of a crease in the rest state (rad): a crease flat in the reference has no
/// fold direction.
pub const MIN_REST_FOLD: f64 = 1e-3;

impl Pattern {
    /// The index of a vertex name: a name of `names` or `v<k>`.
    pub fn vertex(&self, name: &str) -> Option<usize> {
        if let Some((_, k)) = self.names.iter().find(|(n, _)| n == name) {
            return Some(*k);
        }
        indexed_vertex(name, self.flat.len())
    }

    /// Validates the shapes and the topology and labels the facets (assignments not checked).
    fn label(&self) -> Result<Labelled, PatternError> {
        let nv = self.flat.len();
        if nv == 0 || self.facets.is_empty() {
            return perr("the pattern has no vertices or no facets");
        }
        if self.folded.len() != nv {
            return perr(format!(
                "the folded rest state has {} vertices, the flat pattern {nv}",
                self.folded.len()
            ));
        }
        for (k, p) in self.flat.iter().enumerate() {
            if !p.iter().all(|x| x.is_finite()) {
                return perr(format!("vertex {k}: flat coordinates {p:?} are not finite"));
            }
        }
        for (k, p) in self.folded.iter().enumerate() {
            if !p.iter().all(|x| x.is_finite()) {
                return perr(format!(
                    "vertex {k}: folded coordinates {p:?} are not finite"
                ));
            }
        }
        for (name, k) in &self.names {
            if *k >= nv {
                return perr(format!(
                    "vertex name {name:?} refers to vertex {k}, the pattern has {nv}"
                ));
            }
        }
        // Facets: distinct vertices in range, parallelograms flat and folded, congruent.
        for (f, q) in self.facets.iter().enumerate() {
            if q.iter().any(|&k| k >= nv) {
                return perr(format!(
                    "facet {f}: vertex index out of range in {q:?} ({nv} vertices)"
                ));
            }
            let mut s = *q;
            s.sort_unstable();
            if s.windows(2).any(|w| w[0] == w[1]) {
                return perr(format!("facet {f}: repeated vertex in {q:?}"));
            }
            let p: Vec<Vector2<f64>> = q.iter().map(|&k| v2(self.flat[k])).collect();
            let (a, b) = (p[1] - p[0], p[3] - p[0]);
            let size = a.norm().max(b.norm());
            let area = a.x * b.y - a.y * b.x;
            if area.abs() <= 1e-6 * size * size || !area.is_finite() {
                return perr(format!(
                    "facet {f}: degenerate (zero area) in the flat pattern"
                ));
            }
            let gap = (p[0] + p[2] - p[1] - p[3]).norm();
            if gap > SHAPE_TOLERANCE * size {
                return perr(format!(
                    "facet {f} is not a parallelogram in the flat pattern (v0 + v2 − v1 − v3 = {gap:.3e} m, more than {SHAPE_TOLERANCE:e} of its size): the ANCF plate element is a parallelogram; write coordinates with full precision"
                ));
            }
            let r: Vec<Vector3<f64>> = q.iter().map(|&k| v3(self.folded[k])).collect();
            let (ra, rb) = (r[1] - r[0], r[3] - r[0]);
            let gap = (r[0] + r[2] - r[1] - r[3]).norm();
            if gap > SHAPE_TOLERANCE * size {
                return perr(format!(
                    "facet {f} is not a parallelogram in the folded rest state (v0 + v2 − v1 − v3 = {gap:.3e} m)"
                ));
            }
            let dev = (ra.norm() - a.norm())
                .abs()
                .max((rb.norm() - b.norm()).abs())
                .max((ra.dot(&rb) - a.dot(&b)).abs() / size);
            if dev > 1e-7 * size {
                return perr(format!(
                    "facet {f} is not congruent to its flat shape in the folded rest state (sides or angle differ by {dev:.3e} m): the rest state must be a rigid folding of the sheet"
                ));
            }
        }
        let mut used = vec![false; nv];
        for q in &self.facets {
            for &k in q {
                used[k] = true;
            }
        }
        if let Some(k) = used.iter().position(|u| !u) {
            return perr(format!(
                "vertex {k} belongs to no facet (remove it, or give it a facet)"
            ));
        }
        // Sides → facets.
        let mut sides: HashMap<(usize, usize), Vec<(usize, usize)>> = HashMap::new();
        let mut side_order: Vec<(usize, usize)> = Vec::new();
        for (f, q) in self.facets.iter().enumerate() {
            for s in 0..4 {
                let k = side_key(q[s], q[(s + 1) % 4]);
                let e = sides.entry(k).or_default();
                if e.is_empty() {
                    side_order.push(k);
                }
                e.push((f, s));
            }
        }
        for k in &side_order {
            let fs = &sides[k];
            if fs.len() > 2 {
                return perr(format!(
                    "the side between vertices {} and {} belongs to {} facets ({:?}); a crease joins two",
                    k.0,
                    k.1,
                    fs.len(),
                    fs.iter().map(|x| x.0).collect::<Vec<_>>()
                ));
            }
        }
        let mut crease_of: HashMap<(usize, usize), usize> = HashMap::new();
        for (c, cr) in self.creases.iter().enumerate() {
            let [u, v] = cr.vertices;
            let k = side_key(u, v);
            match sides.get(&k) {
                None => {
                    return perr(format!(
                        "crease {c} (vertices {u}–{v}) is not a side of any facet"
                    ))
                }
                Some(fs) if fs.len() == 1 => {
                    return perr(format!(
                        "crease {c} (vertices {u}–{v}) lies on the boundary (facet {} only)",
                        fs[0].0
                    ))
                }
                _ => {}
            }
            if crease_of.insert(k, c).is_some() {
                return perr(format!("crease {c} (vertices {u}–{v}) is listed twice"));
            }
        }
        for k in &side_order {
            let fs = &sides[k];
            if fs.len() == 2 && !crease_of.contains_key(k) {
                return perr(format!(
                    "facets {} and {} share the side {}–{}, which is not a crease: a flat fold between two parallelograms is one facet (merge them), or list the side as a crease",
                    fs[0].0, fs[1].0, k.0, k.1
                ));
            }
        }
        // Orientation: a sign per (facet, side family) so that crease sides run the same way.
        // Side s of facet [v0 v1 v2 v3]: family s % 2, reference direction v0→v1, v1→v2, v3→v2,
        // v0→v3.
        let ref_dir = |q: &[usize; 4], s: usize| match s {
            0 => (q[0], q[1]),
            1 => (q[1], q[2]),
            2 => (q[3], q[2]),
            _ => (q[0], q[3]),
        };
        let nf = self.facets.len();
        let mut links: Vec<Vec<(usize, bool)>> = vec![Vec::new(); 2 * nf];
        for c in &self.creases {
            let fs = &sides[&side_key(c.vertices[0], c.vertices[1])];
            let ((f, s), (g, t)) = (fs[0], fs[1]);
            let same = ref_dir(&self.facets[f], s) == ref_dir(&self.facets[g], t);
            links[2 * f + s % 2].push((2 * g + t % 2, same));
            links[2 * g + t % 2].push((2 * f + s % 2, same));
        }
        let mut sign: Vec<Option<bool>> = vec![None; 2 * nf];
        for start in 0..2 * nf {
            if sign[start].is_some() {
                continue;
            }
            sign[start] = Some(true);
            let mut stack = vec![start];
            while let Some(x) = stack.pop() {
                let sx = sign[x].unwrap();
                for &(y, same) in &links[x] {
                    let want = if same { sx } else { !sx };
                    match sign[y] {
                        None => {
                            sign[y] = Some(want);
                            stack.push(y);
                        }
                        Some(s) if s != want => {
                            return perr(format!(
                                "the creases of facets {} and {} cannot run the same way in both (the strip of facets closes on itself with a twist)",
                                x / 2,
                                y / 2
                            ));
                        }
                        _ => {}
                    }
                }
            }
        }
        let corners: Vec<[usize; 4]> = self
            .facets
            .iter()
            .enumerate()
            .map(|(f, q)| {
                let (p, s) = (sign[2 * f].unwrap(), sign[2 * f + 1].unwrap());
                match (p, s) {
                    (true, true) => [q[0], q[1], q[2], q[3]],
                    (false, true) => [q[1], q[0], q[3], q[2]],
                    (true, false) => [q[3], q[2], q[1], q[0]],
                    (false, false) => [q[2], q[3], q[0], q[1]],
                }
            })
            .collect();
        let flip: Vec<bool> = corners
            .iter()
            .map(|c| {
                let (a, b) = (
                    v2(self.flat[c[1]]) - v2(self.flat[c[0]]),
                    v2(self.flat[c[3]]) - v2(self.flat[c[0]]),
                );
                a.x * b.y - a.y * b.x < 0.0
            })
            .collect();
        let edge_of = |f: usize, u: usize, v: usize| edge_index(&corners[f], side_key(u, v));
        let mut creases = Vec::with_capacity(self.creases.len());
        for c in &self.creases {
            let fs = &sides[&side_key(c.vertices[0], c.vertices[1])];
            let (f, g) = (fs[0].0, fs[1].0);
            let (ef, eg) = (
                edge_of(f, c.vertices[0], c.vertices[1]),
                edge_of(g, c.vertices[0], c.vertices[1]),
            );
            // Facet i: the one whose edge index is larger, the lower facet index on a tie.
            creases.push(if ef > eg || (ef == eg && f < g) {
                CreaseEdges {
                    fi: f,
                    ei: ef,
                    fj: g,
                    ej: eg,
                }
            } else {
                CreaseEdges {
                    fi: g,
                    ei: eg,
                    fj: f,
                    ej: ef,
                }
            });
        }
        Ok(Labelled {
            corners,
            flip,
            creases,
            sides,
            side_order,
        })
    }

    /// Validates the pattern and labels its facets.
    pub fn check(&self) -> Result<CheckedPattern, PatternError> {
        let l = self.label()?;
        let mut rest_angles = Vec::with_capacity(self.creases.len());
        let mut wrong = Vec::new();
        for (ci, (c, ce)) in self.creases.iter().zip(&l.creases).enumerate() {
            let (theta, valley) = self.rest_fold(&l.corners, &l.flip, ce);
            if (std::f64::consts::PI - theta).abs() < MIN_REST_FOLD {
                return perr(format!(
                    "crease {ci} (vertices {}–{}) is flat in the folded rest state (θ = {:.4}°): a crease flat in the reference has no fold direction; give a folded rest state",
                    c.vertices[0],
                    c.vertices[1],
                    theta.to_degrees()
                ));
            }
            if valley != (c.assignment == Assignment::Valley) {
                wrong.push(ci);
            }
            rest_angles.push(theta);
        }
        // The sheet may be seen from either side: all assignments reversed is the same folding.
        if !wrong.is_empty() && wrong.len() != self.creases.len() {
            return perr(format!(
                "creases {wrong:?} fold against their mountain/valley assignment in the folded rest state"
            ));
        }
        // Connectivity through creases.
        let nf = self.facets.len();
        let mut next: Vec<Vec<usize>> = vec![Vec::new(); nf];
        for c in &l.creases {
            next[c.fi].push(c.fj);
            next[c.fj].push(c.fi);
        }
        let mut seen = vec![false; nf];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(f) = stack.pop() {
            for &g in &next[f] {
                if !seen[g] {
                    seen[g] = true;
                    stack.push(g);
                }
            }
        }
        if let Some(f) = seen.iter().position(|s| !s) {
            return perr(format!(
                "facet {f} is not joined to facet 0 through creases: the pattern must be one piece"
            ));
        }
        let outline = self.boundary_loop(&l.corners, &l.sides, &l.side_order)?;
        Ok(CheckedPattern {
            pattern: self.clone(),
            corners: l.corners,
            flip: l.flip,
            creases: l.creases,
            outline,
            rest_angles,
        })
    }

    /// Fold angle θ (π = flat) of a crease in the rest state, and whether it folds as a valley
    /// (the facets turn towards the flat sheet's +z side).
    fn rest_fold(&self, corners: &[[usize; 4]], flip: &[bool], c: &CreaseEdges) -> (f64, bool) {
        let top = |f: usize| {
            let k = corners[f];
            let p0 = v3(self.folded[k[0]]);
            let n = (v3(self.folded[k[1]]) - p0).cross(&(v3(self.folded[k[3]]) - p0));
            let n = if flip[f] { -n } else { n };
            (p0, n.normalize())
        };
        let centroid = |f: usize| {
            self.facets[f]
                .iter()
                .map(|&k| v3(self.folded[k]))
                .sum::<Vector3<f64>>()
                / 4.0
        };
        let (pi, ni) = top(c.fi);
        let (_, nj) = top(c.fj);
        let rise = (centroid(c.fj) - pi).dot(&ni);
        let gamma = ni.cross(&nj).norm().atan2(ni.dot(&nj));
        (std::f64::consts::PI - gamma, rise > 0.0)
    }

    /// The one boundary loop as (facet, edge, reversed), starting at facet 0's first boundary
    /// edge.
    fn boundary_loop(
        &self,
        corners: &[[usize; 4]],
        sides: &HashMap<(usize, usize), Vec<(usize, usize)>>,
        side_order: &[(usize, usize)],
    ) -> Result<Vec<(usize, usize, bool)>, PatternError> {
        let mut at: HashMap<usize, Vec<(usize, usize)>> = HashMap::new();
        let mut n_boundary = 0;
        for k in side_order {
            let fs = &sides[k];
            if fs.len() == 1 {
                n_boundary += 1;
                let f = fs[0].0;
                let e = edge_index(&corners[f], *k);
                at.entry(k.0).or_default().push((f, e));
                at.entry(k.1).or_default().push((f, e));
            }
        }
        if let Some((v, _)) = at.iter().find(|(_, es)| es.len() != 2) {
            return perr(format!(
                "vertex {v} has {} boundary sides: the sheet's boundary must be one simple loop",
                at[v].len()
            ));
        }
        // Start: facet 0's lowest boundary edge, forward (else the first boundary side).
        let (f0, e0) = (0..4)
            .find_map(|e| {
                let [a, b] = edge_vertices(&corners[0], e);
                (sides[&side_key(a, b)].len() == 1).then_some((0, e))
            })
            .or_else(|| {
                side_order.iter().find(|k| sides[k].len() == 1).map(|k| {
                    let f = sides[k][0].0;
                    (f, edge_index(&corners[f], *k))
                })
            })
            .ok_or_else(|| PatternError("the pattern has no boundary".into()))?;
        let mut out = vec![(f0, e0, false)];
        let [start, mut cur] = edge_vertices(&corners[f0], e0);
        let mut last = (f0, e0);
        while cur != start {
            let next = *at[&cur].iter().find(|x| **x != last).unwrap();
            let [a, b] = edge_vertices(&corners[next.0], next.1);
            let reversed = b == cur;
            out.push((next.0, next.1, reversed));
            cur = if reversed { a } else { b };
            last = next;
            if out.len() > n_boundary {
                break;
            }
        }
        if out.len() != n_boundary {
            return perr(format!(
                "the boundary is not one loop ({} of its {n_boundary} sides in the loop through facet 0): holes and separate pieces are not modelled",
                out.len()
            ));
        }
        Ok(out)
    }

    /// Each crease's fold angle θ in the rest state and whether it folds as a valley, from the
    /// geometry alone (the listed assignments are not consulted).
    pub fn rest_folds(&self) -> Result<Vec<(f64, bool)>, PatternError> {
        let l = self.label()?;
        Ok(l.creases
            .iter()
            .map(|ce| self.rest_fold(&l.corners, &l.flip, ce))
            .collect())
    }
}

/// Folds a flat pattern rigidly by its creases' fold angles: `angles[k]` is crease k's angle from
/// flat (rad, > 0; valleys turn their facets to the sheet's +z side, mountains to −z). Facet 0
/// stays in z = 0; every other facet is placed by composing the rotations about the creases of a
/// spanning tree of the facets from facet 0. The folding must close: every vertex must land on
/// one point from each of its facets (1e-9 of the facet size), else the angles are no rigid
/// folding of the pattern and the message names the vertex. Returns the folded coordinates.
pub fn fold_rigidly(
    flat: &[[f64; 2]],
    facets: &[[usize; 4]],
    creases: &[PatternCrease],
    angles: &[f64],
) -> Result<Vec<[f64; 3]>, PatternError> {
    use nalgebra::{Matrix3, Rotation3, Unit};
    let nv = flat.len();
    if facets.is_empty() || angles.len() != creases.len() {
        return perr("folding needs facets and one angle per crease");
    }
    if facets.iter().flatten().any(|&k| k >= nv)
        || creases.iter().any(|c| c.vertices.iter().any(|&k| k >= nv))
    {
        return perr("folding: a vertex index is out of range");
    }
    let p3 = |k: usize| Vector3::new(flat[k][0], flat[k][1], 0.0);
    let mut side_facets: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (f, q) in facets.iter().enumerate() {
        for s in 0..4 {
            side_facets
                .entry(side_key(q[s], q[(s + 1) % 4]))
                .or_default()
                .push(f);
        }
    }
    // Per facet: x ↦ R x + t.
    let mut placed: Vec<Option<(Matrix3<f64>, Vector3<f64>)>> = vec![None; facets.len()];
    placed[0] = Some((Matrix3::identity(), Vector3::zeros()));
    let mut queue = std::collections::VecDeque::from([0usize]);
    let centroid = |f: usize| facets[f].iter().map(|&k| p3(k)).sum::<Vector3<f64>>() / 4.0;
    while let Some(f) = queue.pop_front() {
        let (rf, tf) = placed[f].expect("queued facets are placed");
        for (c, cr) in creases.iter().enumerate() {
            let [u, w] = cr.vertices;
            let Some(fs) = side_facets.get(&side_key(u, w)) else {
                continue;
            };
            if fs.len() != 2 || !fs.contains(&f) {
                continue;
            }
            let g = if fs[0] == f { fs[1] } else { fs[0] };
            if placed[g].is_some() {
                continue;
            }
            let a = angles[c];
            if !(a.is_finite() && a.abs() < std::f64::consts::PI) {
                return perr(format!("crease {c}: fold angle {a} rad is not in (−π, π)"));
            }
            let axis = p3(w) - p3(u);
            if axis.norm() == 0.0 {
                return perr(format!("crease {c}: its two vertices coincide"));
            }
            let axis = Unit::new_normalize(axis);
            // The sense that turns facet g's centroid to +z (valley) or −z (mountain).
            let up = cr.assignment == Assignment::Valley;
            let turn = |sign: f64| Rotation3::from_axis_angle(&axis, sign * a.abs()).into_inner();
            let rg = {
                let r = turn(1.0);
                let z = (r * (centroid(g) - p3(u))).z;
                if (z > 0.0) == up {
                    r
                } else {
                    turn(-1.0)
                }
            };
            // Local: x ↦ u + Rg (x − u); then the parent's transform.
            let r = rf * rg;
            let t = rf * (p3(u) - rg * p3(u)) + tf;
            placed[g] = Some((r, t));
            queue.push_back(g);
        }
    }
    if let Some(f) = placed.iter().position(Option::is_none) {
        return perr(format!(
            "facet {f} is not joined to facet 0 through creases: the pattern must be one piece"
        ));
    }
    let mut out: Vec<Option<Vector3<f64>>> = vec![None; nv];
    for (f, q) in facets.iter().enumerate() {
        let (r, t) = placed[f].unwrap();
        let size = (p3(q[1]) - p3(q[0]))
            .norm()
            .max((p3(q[3]) - p3(q[0])).norm());
        for &k in q {
            let x = r * p3(k) + t;
            match out[k] {
                None => out[k] = Some(x),
                Some(y) if (x - y).norm() > 1e-9 * size => {
                    return perr(format!(
                        "the fold angles do not close around vertex {k} (facet {f} puts it {:.3e} m from where another facet does): they are no rigid folding of the pattern",
                        (x - y).norm()
                    ));
                }
                _ => {}
            }
        }
    }
    out.iter()
        .enumerate()
        .map(|(k, x)| {
            x.map(|x| [x.x, x.y, x.z])
                .ok_or_else(|| PatternError(format!("vertex {k} belongs to no facet")))
        })
        .collect()
}

impl Pattern {
    /// The crease length of each crease (m, flat).
    pub fn crease_lengths(&self) -> Vec<f64> {
        self.creases
            .iter()
            .map(|c| (v2(self.flat[c.vertices[1]]) - v2(self.flat[c.vertices[0]])).norm())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pattern of two unit squares folded 90° about the y axis: crease v1–v4.
    fn two_squares(fold: f64) -> Pattern {
        let (s, c) = fold.sin_cos();
        Pattern {
            flat: vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [2.0, 0.0],
                [0.0, 1.0],
                [1.0, 1.0],
                [2.0, 1.0],
            ],
            folded: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0 + c, 0.0, s],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [1.0 + c, 1.0, s],
            ],
            facets: vec![[0, 1, 4, 3], [1, 2, 5, 4]],
            creases: vec![PatternCrease {
                vertices: [1, 4],
                assignment: Assignment::Valley,
            }],
            names: vec![],
        }
    }

    #[test]
    fn a_folded_pair_is_labelled_and_its_angle_read() {
        let c = two_squares(0.5).check().unwrap();
        assert!((c.rest_angles[0] - (std::f64::consts::PI - 0.5)).abs() < 1e-12);
        let ce = c.creases[0];
        let (ei, ej) = (
            edge_vertices(&c.corners[ce.fi], ce.ei),
            edge_vertices(&c.corners[ce.fj], ce.ej),
        );
        assert_eq!(ei, ej, "the crease runs the same way in both facets");
        // Folding up (+z) is a valley; a mountain assignment of the single crease is the same
        // folding seen from below and is accepted.
        let mut m = two_squares(0.5);
        m.creases[0].assignment = Assignment::Mountain;
        assert!(m.check().is_ok());
    }

    #[test]
    fn bad_patterns_are_refused_naming_what_is_wrong() {
        let flat = two_squares(0.0).check().unwrap_err().0;
        assert!(flat.contains("crease 0") && flat.contains("flat"), "{flat}");
        let mut p = two_squares(0.5);
        p.flat[5] = [2.0, 1.1];
        let e = p.check().unwrap_err().0;
        assert!(e.contains("facet 1 is not a parallelogram"), "{e}");
        let mut p = two_squares(0.5);
        p.folded[2][2] += 0.1;
        p.folded[5][2] += 0.1;
        let e = p.check().unwrap_err().0;
        assert!(e.contains("facet 1 is not congruent"), "{e}");
        let mut p = two_squares(0.5);
        p.creases.clear();
        let e = p.check().unwrap_err().0;
        assert!(e.contains("not a crease"), "{e}");
        let mut p = two_squares(0.5);
        p.creases[0].vertices = [0, 3];
        let e = p.check().unwrap_err().0;
        assert!(e.contains("boundary"), "{e}");
        let mut p = two_squares(0.5);
        p.flat.push([5.0, 5.0]);
        p.folded.push([5.0, 5.0, 0.0]);
        let e = p.check().unwrap_err().0;
        assert!(e.contains("vertex 6 belongs to no facet"), "{e}");
        let mut p = two_squares(0.5);
        p.facets[1] = [1, 2, 5, 5];
        let e = p.check().unwrap_err().0;
        assert!(e.contains("facet 1: repeated vertex"), "{e}");
    }
}
