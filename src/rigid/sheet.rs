//! Rigid Miura-ori sheet of m × n units as a one-DOF mechanism in the unit's q = θ1.
//!
//! The sheet is the unit's rigid kinematics repeated on the lattice T1 = A − C, T2 = B − D
//! ([`crate::pattern::SheetLayout`]); every crease angle is read off the normals of its two
//! facets (as for the unit, [`fold_angle`] with the sign fixed on a folded state), the dragging
//! forces act at the sheet's four corners as the unit's do at E…H, and ρ is the projected area of
//! the sheet's outline over its flat area.

use super::jet::{JVec3, Jet};
use super::mechanism::{fold_angle, FacetPose, Mechanism, Pose};
use super::MiuraUnit;
use crate::pattern::{edge_vertices, CheckedPattern, Pattern, PatternError, SheetLayout};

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
        let pattern = Pattern::miura_sheet(&unit, 1.0, units).check()?;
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
}
