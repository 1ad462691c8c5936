//! Rigid single-crease Z-fold (§4.1) as a one-DOF mechanism in q = φ (unilateral angle).
//!
//! Frame: crease along y at x = 0, height a·cos φ above Σ0 (z = 0); the free edges slide in Σ0 at
//! x = ±a·sin φ. The bilateral angle is θ = 2φ; a uniform load q per unit length on both edges
//! has work-conjugate displacement U = 2·b·a·sin φ, so equilibrium is M(φ) = q·a·cos φ:
//! the crease moment per length equals q times the crease height.

use super::jet::{JVec3, Jet};
use super::mechanism::{fold_angle, FacetPose, Mechanism, Pose};
use std::f64::consts::FRAC_PI_2;

#[derive(Clone, Debug)]
pub struct ZFold {
    /// Facet length in the deployment direction a (m).
    pub a: f64,
    /// Facet width = crease length b (m).
    pub b: f64,
}

impl Mechanism for ZFold {
    fn pose(&self, q: Jet) -> Pose {
        let (s, c) = (q.sin(), q.cos());
        let z = Jet::constant(0.0);
        let top = c.scale(self.a);
        let p1 = JVec3::new(z, z, top);
        let a1 = JVec3::new(s.scale(self.a), z, -top);
        let b1 = JVec3::constant([0.0, self.b, 0.0]);
        // Facet 2 is parametrised from the far end of the crease so that both normals point
        // the same way (+z) in the flat state.
        let p2 = JVec3::new(z, Jet::constant(self.b), top);
        let a2 = JVec3::new(s.scale(-self.a), z, -top);
        let b2 = JVec3::constant([0.0, -self.b, 0.0]);
        let n1 = a1.cross(&b1);
        let n2 = a2.cross(&b2);
        // Folded states have γ = 2φ − π < 0, so s = −1 gives θ = 2φ.
        let theta = fold_angle(&n1, &n2, &b1, -1.0);
        let x = s.scale(self.a);
        let work_conjugate = x.scale(2.0 * self.b);
        let e1 = p1.add(&a1);
        let outline = vec![
            e1.value(),
            e1.add(&b1).value(),
            p2.add(&a2).value(),
            p2.add(&a2).add(&b2).value(),
        ];
        let profile = vec![
            p1.value(),
            p1.add(&b1).value(),
            e1.value(),
            p2.add(&a2).value(),
        ];
        Pose {
            facets: vec![
                FacetPose {
                    p0: p1,
                    a: a1,
                    b: b1,
                },
                FacetPose {
                    p0: p2,
                    a: a2,
                    b: b2,
                },
            ],
            crease_angles: vec![theta],
            work_conjugate,
            actuator_disp: vec![x],
            outline,
            profile,
        }
    }
    fn q_range(&self) -> (f64, f64) {
        // Folded flat (φ = 0) is the branch cut of the signed angle: stop just short of it.
        (1e-6, FRAC_PI_2)
    }
    fn crease_lengths(&self) -> Vec<f64> {
        vec![self.b]
    }
    fn facet_areas(&self) -> Vec<f64> {
        vec![self.a * self.b; 2]
    }
    fn flat_area(&self) -> f64 {
        2.0 * self.a * self.b
    }
    fn deployment_plane(&self) -> ([f64; 3], [f64; 3]) {
        ([0.0; 3], [0.0, 0.0, 1.0])
    }
    fn actuator_output_names(&self) -> Vec<&'static str> {
        vec!["u"]
    }
}
