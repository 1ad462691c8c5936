//! Rigid four-crease Miura-ori unit (§3.1, §4.2.1) as a one-DOF mechanism in q = θ1.
//!
//! Frame x0y0z0: o at the origin, A and C in the plane y0 = 0 (symmetry), B and D in z0 = 0.
//! With ψ = θ1/2, S = sin γ0 and c0 = −cos γ0 > 0, Eq. 19–20 give sin γ2 = S sin ψ and
//! cos γ1 cos γ2 = c0, hence with w = cos γ2 = √(1 − S² sin² ψ):
//!   cos γ1 = c0/w,  sin γ1 = S cos ψ / w   (because w² − c0² = S² cos² ψ),
//! and the crease directions
//!   i1 = (c0/w, 0, S cos ψ/w), i2 = (−w, S sin ψ, 0), i3 = (−c0/w, 0, S cos ψ/w), i4 = (−w, −S sin ψ, 0).
//! These closed forms are smooth over the whole range, flat (ψ = π/2) included, where Eq. 27 and
//! Eq. 36 are 0/0. Corners: E = A + B, F = B + C, G = C + D, H = D + A (Eq. 32).
//! Facet k spans (i_k, i_{k+1}); its normal i_k × i_{k+1} is +z0 in the flat state.

use super::jet::{JVec3, Jet};
use super::mechanism::{fold_angle, FacetPose, Mechanism, Pose};
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct MiuraUnit {
    /// Crease length L (m).
    pub l: f64,
    /// Obtuse sector angle γ0 (rad).
    pub gamma0: f64,
    /// Orientation s_k of each crease's signed angle (θ in (0, π) when folded).
    orientation: [f64; 4],
}

impl MiuraUnit {
    pub fn new(l: f64, gamma0: f64) -> MiuraUnit {
        let mut m = MiuraUnit {
            l,
            gamma0,
            orientation: [1.0; 4],
        };
        // Fix each crease's sign on a folded configuration: θ = π − s·γ must lie in (0, π).
        let raw = m.raw_angles(Jet::constant(0.3));
        for (o, r) in m.orientation.iter_mut().zip(raw) {
            *o = if r.v >= 0.0 { 1.0 } else { -1.0 };
        }
        m
    }

    /// Mountain/valley signature of the kinematics: crease k folds like crease x1 (true) or
    /// opposite (false).
    pub fn folds_like_x1(&self) -> [bool; 4] {
        let o = self.orientation;
        [true, o[1] == o[0], o[2] == o[0], o[3] == o[0]]
    }

    /// The crease vectors L·i_1 … L·i_4 from o to A, B, C, D.
    pub fn crease_vectors(&self, q: Jet) -> [JVec3; 4] {
        let i = self.directions(q);
        [
            i[0].scale(self.l),
            i[1].scale(self.l),
            i[2].scale(self.l),
            i[3].scale(self.l),
        ]
    }

    fn directions(&self, q: Jet) -> [JVec3; 4] {
        let s = self.gamma0.sin();
        let c0 = -self.gamma0.cos();
        let psi = q.scale(0.5);
        let (sp, cp) = (psi.sin(), psi.cos());
        let w = (Jet::constant(1.0) - (sp * sp).scale(s * s)).sqrt();
        let wi = w.recip();
        let z = Jet::constant(0.0);
        let i1 = JVec3::new(wi.scale(c0), z, cp * wi * s);
        let i2 = JVec3::new(-w, sp.scale(s), z);
        let i3 = JVec3::new(wi.scale(-c0), z, cp * wi * s);
        let i4 = JVec3::new(-w, sp.scale(-s), z);
        [i1, i2, i3, i4]
    }

    /// γ_k = atan2((n_{k−1} × n_k)·i_k, n_{k−1}·n_k) at crease x_k between facets k−1 and k.
    fn raw_angles(&self, q: Jet) -> [Jet; 4] {
        let i = self.directions(q);
        let n: Vec<JVec3> = (0..4).map(|k| i[k].cross(&i[(k + 1) % 4])).collect();
        let mut out = [Jet::default(); 4];
        for k in 0..4 {
            let (ni, nj) = (&n[(k + 3) % 4], &n[k]);
            let y = ni.cross(nj).dot(&i[k]);
            out[k] = Jet::atan2(y, ni.dot(nj));
        }
        out
    }

    /// Unit directions of the dragging forces F1 (at F) and F4 (at E), Eq. 32.
    pub fn force_directions(&self) -> ([f64; 3], [f64; 3]) {
        let h = 0.5 * self.gamma0;
        ([-h.sin(), h.cos(), 0.0], [h.cos(), h.sin(), 0.0])
    }

    /// Eq. 37 as printed (with Eq. 19–20, 24, 27, 35, 36): F1(θ1) for a law with moments
    /// M1 = L·M(θ1), M2 = L·M(θ2) (N·m). Used to cross-check the virtual-work form.
    pub fn eq37_force(&self, theta1: f64, m_total: impl Fn(f64) -> f64) -> f64 {
        let g0 = self.gamma0;
        let g2 = ((theta1 / 2.0).sin() * g0.sin()).asin();
        let g1 = (-g0.cos() / g2.cos()).acos();
        let theta2 = ((g0.cos().powi(2) - (2.0 * g1).cos()) / g0.sin().powi(2)).acos();
        let dth2 = g1.cos().powi(2) * theta1.sin() / (g2.cos().powi(2) * theta2.sin());
        let du1 = self.l
            * ((g2.tan() * g1.cos() - g2.sin()) * (g0 / 2.0).sin() + g2.cos() * (g0 / 2.0).cos());
        let du4 = self.l
            * ((g2.tan() * g1.cos() + g2.sin()) * (g0 / 2.0).cos() + g2.cos() * (g0 / 2.0).sin());
        let dg2 = g0.sin() / (2.0 * g2.cos()) * (theta1 / 2.0).cos();
        (m_total(theta1) + m_total(theta2) * dth2) / (du1 + du4 * (g0 / 2.0).tan()) / dg2
    }
}

impl Mechanism for MiuraUnit {
    fn pose(&self, q: Jet) -> Pose {
        let i = self.directions(q);
        let p: Vec<JVec3> = i.iter().map(|d| d.scale(self.l)).collect();
        let o = JVec3::constant([0.0; 3]);
        let facets = (0..4)
            .map(|k| FacetPose {
                p0: o,
                a: p[k],
                b: p[(k + 1) % 4],
            })
            .collect();
        let n: Vec<JVec3> = (0..4).map(|k| i[k].cross(&i[(k + 1) % 4])).collect();
        let crease_angles = (0..4)
            .map(|k| fold_angle(&n[(k + 3) % 4], &n[k], &i[k], self.orientation[k]))
            .collect();
        let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
        let e = a.add(&b);
        let f = b.add(&c);
        let g = c.add(&d);
        let h = d.add(&a);
        let (f1, f4) = self.force_directions();
        let u1 = f.dot_const(f1);
        let u4 = e.dot_const(f4);
        let work_conjugate = (u1 + u4 * (0.5 * self.gamma0).tan()).scale(2.0);
        let outline = [a, e, b, f, c, g, d, h].iter().map(|v| v.value()).collect();
        let profile = [o, a, b, c, d, e, f, g, h]
            .iter()
            .map(|v| v.value())
            .collect();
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
        // Folded flat (θ1 = 0) is the branch cut of the signed angles: stop just short of it.
        (1e-6, PI)
    }
    fn crease_lengths(&self) -> Vec<f64> {
        vec![self.l; 4]
    }
    fn facet_areas(&self) -> Vec<f64> {
        vec![self.l * self.l * self.gamma0.sin(); 4]
    }
    fn flat_area(&self) -> f64 {
        4.0 * self.l * self.l * self.gamma0.sin()
    }
    fn deployment_plane(&self) -> ([f64; 3], [f64; 3]) {
        ([0.0; 3], [0.0, 0.0, 1.0])
    }
    fn actuator_output_names(&self) -> Vec<&'static str> {
        vec!["u1", "u4"]
    }
}
