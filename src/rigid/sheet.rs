//! Rigid Miura-ori sheet of m × n units as a one-DOF mechanism in the unit's q = θ1.
//!
//! The sheet is the unit's rigid kinematics repeated on the lattice T1 = A − C, T2 = B − D
//! ([`crate::rigid::sheet::SheetLayout`]); every crease angle is read off the normals of its two
//! facets (as for the unit, [`fold_angle`] with the sign fixed on a folded state), the dragging
//! forces act at the sheet's four corners as the unit's do at E…H, and ρ is the projected area of
//! the sheet's outline over its flat area.

use super::jet::{JVec3, Jet};
use super::mechanism::{fold_angle, FacetPose, Mechanism, Pose};
use super::MiuraUnit;
use crate::pattern::{
    edge_vertices, side_key, Assignment, CheckedPattern, Pattern, PatternCrease, PatternError,
};
use std::collections::HashMap;

/// Miura-ori sheet of `units` = [m, n] units (§3's four-facet unit, repeated m times along
/// the straight creases x1–x3 and n times along the zigzag x2–x4), folded rigidly at the
/// unit's coordinate q = θ1. The units translate by T1 = A − C and T2 = B − D, which stay in
/// the deployment plane z0 = 0 as the sheet folds, so the sheet is the unit's rigid
/// kinematics repeated and its ρ(q) is the unit's.
///
/// Facets of unit (i, j): 4(i + m·j) + k, k = 0…3 as in the unit ([o, p_k, p_k + p_{k+1},
/// p_{k+1}]). Names: the reference unit (i, j) = (m/2, n/2) (integer division; the centre for
/// odd counts) keeps the unit's names o, A…H, with o at the origin; the sheet's corners are
/// corner_E (unit (m−1, n−1)), corner_F (0, n−1), corner_G (0, 0), corner_H (m−1, 0).
/// Creases are the shared sides in facet order, each with the assignment of its rest fold.
pub fn sheet_pattern(unit: &MiuraUnit, q: f64, units: [usize; 2]) -> Pattern {
    let sheet = SheetLayout::new(unit, units);
    let folded = sheet.positions(unit, Jet::constant(q));
    let flat = sheet.positions(unit, Jet::constant(std::f64::consts::PI));
    let flat: Vec<[f64; 2]> = flat
        .iter()
        .map(|p| {
            let v = p.value();
            [v[0], v[1]]
        })
        .collect();
    let folded: Vec<[f64; 3]> = folded.iter().map(|p| p.value()).collect();
    let mut p = Pattern {
        flat,
        folded,
        facets: sheet.facets.clone(),
        creases: Vec::new(),
        names: sheet.names.clone(),
    };
    // Creases: every side two facets share, in facet and side order.
    let mut count: HashMap<(usize, usize), usize> = HashMap::new();
    for f in &p.facets {
        for s in 0..4 {
            *count.entry(side_key(f[s], f[(s + 1) % 4])).or_default() += 1;
        }
    }
    let mut listed = std::collections::HashSet::new();
    for f in &p.facets {
        for s in [0, 1, 2, 3] {
            let (u, v) = (f[s], f[(s + 1) % 4]);
            if count[&side_key(u, v)] == 2 && listed.insert(side_key(u, v)) {
                p.creases.push(PatternCrease {
                    vertices: [u.min(v), u.max(v)],
                    assignment: Assignment::Valley,
                });
            }
        }
    }
    // Assignments from the rest fold.
    if let Ok(folds) = p.rest_folds() {
        for (cr, (_, valley)) in p.creases.iter_mut().zip(folds) {
            cr.assignment = if valley {
                Assignment::Valley
            } else {
                Assignment::Mountain
            };
        }
    }
    p
}

/// Unit point k of a Miura-ori unit pose: 0 = o, 1…4 = A…D (L·i_1…L·i_4), 5…8 = E…H.
fn unit_point(p: &[crate::rigid::jet::JVec3; 4], k: usize) -> crate::rigid::jet::JVec3 {
    match k {
        0 => crate::rigid::jet::JVec3::constant([0.0; 3]),
        1..=4 => p[k - 1],
        _ => p[k - 5].add(&p[(k - 4) % 4]),
    }
}

/// The topology of a Miura-ori sheet of m × n units and how its vertices follow from the unit's
/// pose: vertex = (i − i_ref)·T1 + (j − j_ref)·T2 + unit point, T1 = A − C, T2 = B − D.
#[derive(Clone, Debug)]
pub struct SheetLayout {
    pub units: [usize; 2],
    /// Per vertex: the unit offsets (relative to the reference unit) and the unit point.
    recipe: Vec<(f64, f64, usize)>,
    pub facets: Vec<[usize; 4]>,
    pub names: Vec<(String, usize)>,
}

impl SheetLayout {
    pub fn new(unit: &MiuraUnit, units: [usize; 2]) -> SheetLayout {
        let [m, n] = units;
        let (ir, jr) = ((m / 2) as f64, (n / 2) as f64);
        let flat = unit.crease_vectors(Jet::constant(std::f64::consts::PI));
        let t1 = flat[0].sub(&flat[2]).value();
        let t2 = flat[1].sub(&flat[3]).value();
        let grid = 1e-6 * unit.l;
        let mut index: HashMap<(i64, i64), usize> = HashMap::new();
        let mut recipe = Vec::new();
        let mut facets = Vec::new();
        let mut point_of = |i: usize, j: usize, k: usize| {
            let (di, dj) = (i as f64 - ir, j as f64 - jr);
            let p = unit_point(&flat, k).value();
            let x = p[0] + di * t1[0] + dj * t2[0];
            let y = p[1] + di * t1[1] + dj * t2[1];
            let key = ((x / grid).round() as i64, (y / grid).round() as i64);
            *index.entry(key).or_insert_with(|| {
                recipe.push((di, dj, k));
                recipe.len() - 1
            })
        };
        let mut names = Vec::new();
        for j in 0..n {
            for i in 0..m {
                for k in 0..4 {
                    // Facet k of the unit: o, p_k, p_k + p_{k+1}, p_{k+1}.
                    facets.push([
                        point_of(i, j, 0),
                        point_of(i, j, k + 1),
                        point_of(i, j, k + 5),
                        point_of(i, j, (k + 1) % 4 + 1),
                    ]);
                }
                if i == m / 2 && j == n / 2 {
                    for (k, name) in ["o", "A", "B", "C", "D", "E", "F", "G", "H"]
                        .iter()
                        .enumerate()
                    {
                        names.push((name.to_string(), point_of(i, j, k)));
                    }
                }
            }
        }
        for (name, i, j, k) in [
            ("corner_E", m - 1, n - 1, 5),
            ("corner_F", 0, n - 1, 6),
            ("corner_G", 0, 0, 7),
            ("corner_H", m - 1, 0, 8),
        ] {
            names.push((name.to_string(), point_of(i, j, k)));
        }
        SheetLayout {
            units,
            recipe,
            facets,
            names,
        }
    }

    /// The vertices at the unit's coordinate q (jets carry the derivatives through q).
    pub fn positions(&self, unit: &MiuraUnit, q: Jet) -> Vec<crate::rigid::jet::JVec3> {
        let p = unit.crease_vectors(q);
        let t1 = p[0].sub(&p[2]);
        let t2 = p[1].sub(&p[3]);
        self.recipe
            .iter()
            .map(|&(di, dj, k)| {
                let mut v = unit_point(&p, k);
                if di != 0.0 {
                    v = v.add(&t1.scale(di));
                }
                if dj != 0.0 {
                    v = v.add(&t2.scale(dj));
                }
                v
            })
            .collect()
    }

    /// The vertex of unit point k of unit (i, j), if the sheet has it (for tests).
    pub fn vertex_of(&self, unit: &MiuraUnit, i: usize, j: usize, k: usize) -> Option<usize> {
        let [m, n] = self.units;
        let (di, dj) = (i as f64 - (m / 2) as f64, j as f64 - (n / 2) as f64);
        let flat = self.positions(unit, Jet::constant(std::f64::consts::PI));
        let p = unit.crease_vectors(Jet::constant(std::f64::consts::PI));
        let t1 = p[0].sub(&p[2]).value();
        let t2 = p[1].sub(&p[3]).value();
        let u = unit_point(&p, k).value();
        let x = u[0] + di * t1[0] + dj * t2[0];
        let y = u[1] + di * t1[1] + dj * t2[1];
        flat.iter().position(|v| {
            let w = v.value();
            (w[0] - x).abs() < 1e-9 * unit.l && (w[1] - y).abs() < 1e-9 * unit.l
        })
    }
}

#[derive(Clone, Debug)]
pub struct MiuraSheet {
    pub unit: MiuraUnit,
    pub layout: SheetLayout,
    /// The labelled pattern (its topology and labelling hold for every q).
    pub pattern: CheckedPattern,
    orientation: Vec<f64>,
    lengths: Vec<f64>,
    /// Vertices corner_F, corner_G, corner_E, corner_H.
    corners: [usize; 4],
}

impl MiuraSheet {
    pub fn new(unit: MiuraUnit, units: [usize; 2]) -> Result<MiuraSheet, PatternError> {
        let layout = SheetLayout::new(&unit, units);
        let pattern = sheet_pattern(&unit, 1.0, units).check()?;
        let lengths = pattern.pattern.crease_lengths();
        let v = |n: &str| pattern.pattern.vertex(n).expect("a sheet corner");
        let corners = [v("corner_F"), v("corner_G"), v("corner_E"), v("corner_H")];
        let mut sheet = MiuraSheet {
            unit,
            layout,
            pattern,
            orientation: Vec::new(),
            lengths,
            corners,
        };
        // Each crease's sign on a folded configuration: θ = π − s·γ in (0, π).
        sheet.orientation = vec![1.0; sheet.lengths.len()];
        let raw = sheet.angles(Jet::constant(0.3));
        sheet.orientation = raw
            .iter()
            .map(|t| {
                if t.v <= std::f64::consts::PI {
                    1.0
                } else {
                    -1.0
                }
            })
            .collect();
        Ok(sheet)
    }

    fn facet_poses(&self, x: &[JVec3]) -> Vec<FacetPose> {
        self.pattern
            .corners
            .iter()
            .map(|c| FacetPose {
                p0: x[c[0]],
                a: x[c[1]].sub(&x[c[0]]),
                b: x[c[3]].sub(&x[c[0]]),
            })
            .collect()
    }

    fn angles_of(&self, x: &[JVec3], facets: &[FacetPose]) -> Vec<Jet> {
        let normal = |f: usize| {
            let n = facets[f].a.cross(&facets[f].b);
            if self.pattern.flip[f] {
                n.scale(-1.0)
            } else {
                n
            }
        };
        self.pattern
            .creases
            .iter()
            .zip(&self.orientation)
            .map(|(c, &s)| {
                let [u, w] = edge_vertices(&self.pattern.corners[c.fi], c.ei);
                fold_angle(&normal(c.fi), &normal(c.fj), &x[w].sub(&x[u]), s)
            })
            .collect()
    }

    fn angles(&self, q: Jet) -> Vec<Jet> {
        let x = self.layout.positions(&self.unit, q);
        let f = self.facet_poses(&x);
        self.angles_of(&x, &f)
    }
}

impl Mechanism for MiuraSheet {
    fn pose(&self, q: Jet) -> Pose {
        let x = self.layout.positions(&self.unit, q);
        let facets = self.facet_poses(&x);
        let crease_angles = self.angles_of(&x, &facets);
        let (f1, f4) = self.unit.force_directions();
        let t = (0.5 * self.unit.gamma0).tan();
        let mirror = |d: [f64; 3]| [d[0], -d[1], d[2]];
        let [cf, cg, ce, ch] = self.corners;
        let u1 = x[cf].dot_const(f1);
        let u4 = x[ce].dot_const(f4);
        let work_conjugate =
            u1 + x[cg].dot_const(mirror(f1)) + (u4 + x[ch].dot_const(mirror(f4))).scale(t);
        let outline = self
            .pattern
            .outline
            .iter()
            .map(|&(f, e, rev)| {
                let [a, b] = edge_vertices(&self.pattern.corners[f], e);
                x[if rev { b } else { a }].value()
            })
            .collect();
        let profile = x.iter().map(|v| v.value()).collect();
        Pose {
            facets,
            crease_angles,
            work_conjugate,
            actuator_disp: vec![u1, u4],
            outline,
            profile,
        }
    }
    fn q_range(&self) -> (f64, f64) {
        self.unit.q_range()
    }
    fn crease_lengths(&self) -> Vec<f64> {
        self.lengths.clone()
    }
    fn facet_areas(&self) -> Vec<f64> {
        let a = self.unit.facet_areas()[0];
        vec![a; self.pattern.corners.len()]
    }
    fn flat_area(&self) -> f64 {
        self.unit.flat_area() * (self.layout.units[0] * self.layout.units[1]) as f64
    }
    fn deployment_plane(&self) -> ([f64; 3], [f64; 3]) {
        self.unit.deployment_plane()
    }
    fn actuator_output_names(&self) -> Vec<&'static str> {
        vec!["u1", "u4"]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::mechanism::projected_area;

    fn unit() -> MiuraUnit {
        MiuraUnit::new(0.05, 104f64.to_radians())
    }

    #[test]
    fn the_one_unit_sheet_is_the_unit() {
        let (u, s) = (unit(), MiuraSheet::new(unit(), [1, 1]).unwrap());
        for q in [0.2, 1.0, 2.0, 3.1] {
            let (a, b) = (u.pose(Jet::variable(q)), s.pose(Jet::variable(q)));
            for (x, y) in a.crease_angles.iter().zip(&b.crease_angles) {
                assert!((x.v - y.v).abs() < 1e-13 && (x.d - y.d).abs() < 1e-12);
            }
            let w = (a.work_conjugate.d - b.work_conjugate.d).abs();
            assert!(w < 1e-14, "dU/dq differs by {w}");
            let ra = projected_area(&a.outline, [0.0, 0.0, 1.0]) / u.flat_area();
            let rb = projected_area(&b.outline, [0.0, 0.0, 1.0]) / s.flat_area();
            assert!((ra - rb).abs() < 1e-14);
        }
    }

    #[test]
    fn a_sheet_deploys_like_its_unit_and_its_creases_by_family() {
        let u = unit();
        for units in [[2, 2], [3, 3], [3, 2]] {
            let s = MiuraSheet::new(unit(), units).unwrap();
            for q in [0.3, 1.2, 2.5] {
                let (a, b) = (u.pose(Jet::variable(q)), s.pose(Jet::variable(q)));
                let ra = projected_area(&a.outline, [0.0, 0.0, 1.0]) / u.flat_area();
                let rb = projected_area(&b.outline, [0.0, 0.0, 1.0]) / s.flat_area();
                assert!((ra - rb).abs() < 1e-13, "{units:?} q {q}: rho {ra} vs {rb}");
                // Every crease folds like x1 (the straight creases) or x2 (the zigzag).
                let (t1, t2) = (a.crease_angles[0].v, a.crease_angles[1].v);
                for t in &b.crease_angles {
                    let d = (t.v - t1).abs().min((t.v - t2).abs());
                    assert!(
                        d < 1e-12,
                        "{units:?} q {q}: crease at {} not {t1} or {t2}",
                        t.v
                    );
                }
            }
        }
    }

    #[test]
    fn a_square_sheet_needs_2m_minus_1_times_the_units_force() {
        // m × m units: 2m(2m − 1) creases of each family where the unit has 2, every one at the
        // unit's angle, so the crease resistance is m(2m − 1) times the unit's; the corners'
        // work-conjugate rate is m times the unit's: the equilibrium force is (2m − 1) times.
        use crate::crease::CreaseLaw;
        use crate::rigid::mechanism::RigidSystem;
        let u = RigidSystem::new(Box::new(unit()), CreaseLaw::default_law(), 0.142);
        for m in [2usize, 3, 4] {
            let s = RigidSystem::new(
                Box::new(MiuraSheet::new(unit(), [m, m]).unwrap()),
                CreaseLaw::default_law(),
                0.142,
            );
            for q in [0.5, 1.5, 2.8] {
                let (fu, fs) = (
                    u.equilibrium_load(q).unwrap(),
                    s.equilibrium_load(q).unwrap(),
                );
                let r = fs / fu;
                assert!(
                    (r - (2 * m - 1) as f64).abs() < 1e-10,
                    "{m} x {m} at q {q}: F ratio {r}"
                );
            }
        }
    }

    #[test]
    fn a_sheet_with_one_assignment_reversed_is_refused() {
        // Mixed: in a 2 × 2 sheet, one crease's assignment reversed.
        let mut s = sheet_pattern(&unit(), 1.0, [2, 2]);
        s.creases[5].assignment = match s.creases[5].assignment {
            Assignment::Mountain => Assignment::Valley,
            Assignment::Valley => Assignment::Mountain,
        };
        let e = s.check().unwrap_err().0;
        assert!(e.contains("creases [5] fold against"), "{e}");
    }

    #[test]
    fn sheet_vertices_agree_from_every_unit_and_fold_rigidly() {
        let u = unit();
        for units in [[1, 1], [2, 2], [3, 3], [3, 2]] {
            let sheet = SheetLayout::new(&u, units);
            for q in [0.4, 1.3, 2.9] {
                let x = sheet.positions(&u, Jet::constant(q));
                let p = u.crease_vectors(Jet::constant(q));
                let (t1, t2) = (p[0].sub(&p[2]).value(), p[1].sub(&p[3]).value());
                // The lattice translations stay in the deployment plane.
                assert!(t1[2].abs() < 1e-15 && t2[2].abs() < 1e-15);
                let (ir, jr) = ((units[0] / 2) as f64, (units[1] / 2) as f64);
                for j in 0..units[1] {
                    for i in 0..units[0] {
                        for k in 0..9 {
                            let v = sheet.vertex_of(&u, i, j, k).unwrap();
                            let w = unit_point(&p, k).value();
                            for d in 0..3 {
                                let want = w[d] + (i as f64 - ir) * t1[d] + (j as f64 - jr) * t2[d];
                                assert!(
                                    (x[v].value()[d] - want).abs() < 1e-14,
                                    "{units:?} unit ({i},{j}) point {k}"
                                );
                            }
                        }
                    }
                }
            }
            let (m, n) = (units[0], units[1]);
            let pat = sheet_pattern(&u, 1.0, units);
            assert_eq!(pat.facets.len(), 4 * m * n);
            assert_eq!(pat.flat.len(), (2 * m + 1) * (2 * n + 1));
            assert_eq!(pat.creases.len(), 8 * m * n - 2 * m - 2 * n);
            let c = pat.check().unwrap();
            assert_eq!(c.outline.len(), 4 * (m + n));
            assert!((c.flat_area() - u.flat_area() * (m * n) as f64).abs() < 1e-15);
        }
    }

    #[test]
    fn sheet_vertices_obey_maekawa() {
        // Every interior vertex of a flat-foldable pattern: |#M − #V| = 2.
        let pat = sheet_pattern(&unit(), 1.0, [3, 3]);
        let mut count: HashMap<usize, (i32, i32)> = HashMap::new();
        for c in &pat.creases {
            for v in c.vertices {
                let e = count.entry(v).or_default();
                match c.assignment {
                    Assignment::Mountain => e.0 += 1,
                    Assignment::Valley => e.1 += 1,
                }
            }
        }
        let interior: Vec<_> = count.values().filter(|(m, v)| m + v == 4).collect();
        assert_eq!(interior.len(), 25);
        assert!(interior.iter().all(|(m, v)| (m - v).abs() == 2));
        // The unit's own pattern: x3 alone folds the other way.
        let u = sheet_pattern(&unit(), 1.0, [1, 1]);
        let a: Vec<_> = u.creases.iter().map(|c| c.assignment).collect();
        let odd = (0..4).filter(|&k| a[k] != a[0]).collect::<Vec<_>>();
        assert_eq!(odd, vec![2], "{a:?}");
    }
}
