//! One-degree-of-freedom rigid-panel mechanisms: the common statics and dynamics of the analytic
//! rigid models (§3.1, §4.2.1), independent of which structure they describe.
//!
//! A mechanism gives, for its coordinate q as a [`Jet`], the pose of every facet (a parallelogram
//! p0 + s·a + t·b, s, t ∈ [0, 1]), every crease angle and the work-conjugate displacement U(q) of
//! each unit input. Everything else follows:
//! - generalized force Q(q) = F·U'(q) − Σ_c L_c M(θ_c) θ_c'(q) (virtual work, Eq. 29–30);
//! - kinetic energy T = ½ J(q) q̇², J = Σ_f m_f (|p0'|² + |a'|²/3 + |b'|²/3 + p0'·a' + p0'·b' + a'·b'/2),
//!   exact for uniform rigid laminae;
//! - Lagrange: J q̈ + ½ J' q̇² = Q.

use super::jet::{JVec3, Jet};
use crate::crease::CreaseLaw;

/// A rigid parallelogram facet p0 + s·a + t·b.
#[derive(Clone, Copy, Debug)]
pub struct FacetPose {
    pub p0: JVec3,
    pub a: JVec3,
    pub b: JVec3,
}

/// Everything the models read off a configuration.
#[derive(Clone, Debug)]
pub struct Pose {
    pub facets: Vec<FacetPose>,
    /// Bilateral fold angle θ_c of each crease (rad).
    pub crease_angles: Vec<Jet>,
    /// Work-conjugate displacement of the (single) input: the load's work is F·ΔU (m).
    pub work_conjugate: Jet,
    /// Actuator displacement outputs, absolute (m); the model subtracts the rest values.
    pub actuator_disp: Vec<Jet>,
    /// The outline of the structure (corners in order), for the projected area ρ.
    pub outline: Vec<[f64; 3]>,
    /// Points whose largest distance from Σ0 is the deployment error d_e.
    pub profile: Vec<[f64; 3]>,
}

/// A structure modelled as a one-DOF rigid mechanism.
pub trait Mechanism: Send + Sync + std::fmt::Debug {
    /// The configuration at coordinate q (carry derivatives through `q`).
    fn pose(&self, q: Jet) -> Pose;
    /// Hard stops (q_min, q_max): folded flat and deployed flat.
    fn q_range(&self) -> (f64, f64);
    /// Length L_c of each crease (m).
    fn crease_lengths(&self) -> Vec<f64>;
    /// Area of each facet (m²).
    fn facet_areas(&self) -> Vec<f64>;
    /// Total facet area in the flat configuration A_flat (m²).
    fn flat_area(&self) -> f64;
    /// Σ0: a point and the unit normal of the deployment plane.
    fn deployment_plane(&self) -> ([f64; 3], [f64; 3]);
    /// Names of the actuator displacement outputs.
    fn actuator_output_names(&self) -> Vec<&'static str>;
}

/// Signed fold angle of two facets sharing a crease with direction t (jets):
/// γ = atan2((n_i × n_j)·t̂, n_i·n_j), θ = π − s·γ, s = ±1 fixed by the caller so that folded
/// states have θ ∈ (0, π). Smooth through the flat state θ = π, where Eq. 5's arccos is not.
pub fn fold_angle(ni: &JVec3, nj: &JVec3, t: &JVec3, s: f64) -> Jet {
    let tn = t.norm();
    let y = ni.cross(nj).dot(t) / tn;
    let x = ni.dot(nj);
    Jet::constant(std::f64::consts::PI) - Jet::atan2(y, x).scale(s)
}

/// Projected area of a closed polygon onto the plane with unit normal n (shoelace formula).
pub fn projected_area(points: &[[f64; 3]], n: [f64; 3]) -> f64 {
    let mut s = [0.0; 3];
    let k = points.len();
    for i in 0..k {
        let (p, q) = (points[i], points[(i + 1) % k]);
        s[0] += p[1] * q[2] - p[2] * q[1];
        s[1] += p[2] * q[0] - p[0] * q[2];
        s[2] += p[0] * q[1] - p[1] * q[0];
    }
    0.5 * (s[0] * n[0] + s[1] * n[1] + s[2] * n[2]).abs()
}

/// Largest distance of the points from the plane (p0, n).
pub fn max_distance(points: &[[f64; 3]], p0: [f64; 3], n: [f64; 3]) -> f64 {
    points
        .iter()
        .map(|p| ((p[0] - p0[0]) * n[0] + (p[1] - p0[1]) * n[1] + (p[2] - p0[2]) * n[2]).abs())
        .fold(0.0, f64::max)
}

/// The crease springs and inertia of a mechanism: the pieces of its equations.
#[derive(Debug)]
pub struct RigidSystem {
    pub mech: Box<dyn Mechanism>,
    pub law: CreaseLaw,
    lengths: Vec<f64>,
    masses: Vec<f64>,
}

/// Equilibrium solve failures.
#[derive(Clone, Debug, PartialEq)]
pub enum StaticError {
    /// The equilibrium path turns back before the requested load: a limit point at q with load F.
    LimitPoint { q: f64, load: f64 },
    /// No equilibrium in the admissible range.
    NoEquilibrium,
}

impl RigidSystem {
    /// `areal_mass` = density·thickness (kg/m²).
    pub fn new(mech: Box<dyn Mechanism>, law: CreaseLaw, areal_mass: f64) -> RigidSystem {
        let lengths = mech.crease_lengths();
        let masses = mech.facet_areas().iter().map(|a| a * areal_mass).collect();
        RigidSystem {
            mech,
            law,
            lengths,
            masses,
        }
    }

    /// (R, R') with R(q) = Σ_c L_c M(θ_c) θ_c'(q): the crease resistance.
    pub fn crease_resistance(&self, pose: &Pose) -> (f64, f64) {
        let mut r = 0.0;
        let mut dr = 0.0;
        for (th, l) in pose.crease_angles.iter().zip(&self.lengths) {
            let (m, dm) = self.law.moment_theta(th.v);
            r += l * m * th.d;
            dr += l * (dm * th.d * th.d + m * th.dd);
        }
        (r, dr)
    }

    /// Generalized force Q(q) = F U' − R and its derivative dQ/dq.
    pub fn generalized_force(&self, q: f64, load: f64) -> (f64, f64) {
        let pose = self.mech.pose(Jet::variable(q));
        let (r, dr) = self.crease_resistance(&pose);
        let u = pose.work_conjugate;
        (load * u.d - r, load * u.dd - dr)
    }

    /// The load that holds the mechanism in equilibrium at q: F = R/U' (Eq. 37); None where U' = 0.
    pub fn equilibrium_load(&self, q: f64) -> Option<f64> {
        let pose = self.mech.pose(Jet::variable(q));
        let (r, _) = self.crease_resistance(&pose);
        let g = pose.work_conjugate.d;
        (g.abs() > 1e-300).then(|| r / g)
    }

    /// Crease energy Σ_c L_c ∫_{θ0}^{θ_c} M dθ (J).
    pub fn crease_energy(&self, q: f64) -> f64 {
        let pose = self.mech.pose(Jet::constant(q));
        pose.crease_angles
            .iter()
            .zip(&self.lengths)
            .map(|(th, l)| l * self.law.energy_theta(th.v))
            .sum()
    }

    /// Generalized inertia J(q) and J'(q) (kg·m²).
    pub fn inertia(&self, pose: &Pose) -> (f64, f64) {
        let mut j = 0.0;
        let mut dj = 0.0;
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        for (f, m) in pose.facets.iter().zip(&self.masses) {
            let (p1, a1, b1) = (f.p0.deriv(), f.a.deriv(), f.b.deriv());
            let (p2, a2, b2) = (f.p0.deriv2(), f.a.deriv2(), f.b.deriv2());
            j += m
                * (dot(p1, p1)
                    + dot(a1, a1) / 3.0
                    + dot(b1, b1) / 3.0
                    + dot(p1, a1)
                    + dot(p1, b1)
                    + dot(a1, b1) / 2.0);
            dj += m
                * (2.0 * dot(p1, p2)
                    + 2.0 * dot(a1, a2) / 3.0
                    + 2.0 * dot(b1, b2) / 3.0
                    + dot(p2, a1)
                    + dot(p1, a2)
                    + dot(p2, b1)
                    + dot(p1, b2)
                    + (dot(a2, b1) + dot(a1, b2)) / 2.0);
        }
        (j, dj)
    }

    /// q̈ from the Lagrange equation.
    pub fn acceleration(&self, q: f64, v: f64, load: f64) -> f64 {
        self.acceleration_and_power(q, v, load).0
    }

    /// q̈ from the Lagrange equation and the actuator's power F·U'(q)·q̇ (W), from one pose.
    pub fn acceleration_and_power(&self, q: f64, v: f64, load: f64) -> (f64, f64) {
        let pose = self.mech.pose(Jet::variable(q));
        let (r, _) = self.crease_resistance(&pose);
        let (j, dj) = self.inertia(&pose);
        let g = pose.work_conjugate.d;
        ((load * g - r - 0.5 * dj * v * v) / j, load * g * v)
    }

    pub fn kinetic_energy(&self, q: f64, v: f64) -> f64 {
        let pose = self.mech.pose(Jet::variable(q));
        0.5 * self.inertia(&pose).0 * v * v
    }

    /// Refines a bracketed root of Q(·, load) on [lo, hi] (Q(lo)·Q(hi) ≤ 0): bisection safeguarding
    /// Newton, to round-off.
    fn refine_root(&self, mut lo: f64, mut hi: f64, load: f64) -> f64 {
        let qlo = self.generalized_force(lo, load).0;
        let sign_lo = qlo.signum();
        let mut x = 0.5 * (lo + hi);
        for _ in 0..200 {
            let (f, df) = self.generalized_force(x, load);
            if f == 0.0 {
                return x;
            }
            if f.signum() == sign_lo {
                lo = x;
            } else {
                hi = x;
            }
            let newton = x - f / df;
            x = if df != 0.0 && newton > lo.min(hi) && newton < lo.max(hi) {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (hi - lo).abs() < 4.0 * f64::EPSILON * (1.0 + x.abs()) {
                break;
            }
        }
        x
    }

    /// The equilibrium for `load` reached by following the equilibrium path from the equilibrium
    /// q_start (held by load_start). The path is scanned in small increments of q in the direction
    /// the load change pushes; a turning point of the equilibrium load before the target is a limit
    /// point (snap-through under load control) and is reported, not jumped over. Arriving at a hard
    /// stop returns the stop.
    pub fn follow_equilibrium(
        &self,
        q_start: f64,
        load_start: f64,
        load: f64,
    ) -> Result<f64, StaticError> {
        let (qmin, qmax) = self.mech.q_range();
        let (q0, _) = self.generalized_force(q_start, load);
        if q0 == 0.0 || load == load_start {
            return Ok(q_start);
        }
        let dir = q0.signum();
        let dq = 0.25_f64.to_radians() * dir;
        let increasing = load > load_start;
        let mut prev_q = q_start;
        let mut prev_load = load_start;
        for _ in 0..100_000 {
            let mut next = prev_q + dq;
            let at_bound = next >= qmax || next <= qmin;
            if at_bound {
                next = if dir > 0.0 { qmax } else { qmin };
            }
            let f = self.generalized_force(next, load).0;
            if f == 0.0 || f.signum() != dir {
                return Ok(self.refine_root(prev_q, next, load));
            }
            if at_bound {
                // The load pushes beyond the stop everywhere on the way: the stop holds it.
                return Ok(next);
            }
            // Still short of the target: the equilibrium load must keep moving toward it.
            if let Some(l) = self.equilibrium_load(next) {
                let toward = if increasing {
                    l > prev_load
                } else {
                    l < prev_load
                };
                if !toward {
                    let (ql, ll) = self.locate_turning_point(prev_q - dq, next, increasing);
                    return Err(StaticError::LimitPoint { q: ql, load: ll });
                }
                prev_load = l;
            }
            prev_q = next;
        }
        Err(StaticError::NoEquilibrium)
    }

    /// Golden-section search for the extremum of the equilibrium load on [a, b].
    fn locate_turning_point(&self, a: f64, b: f64, maximum: bool) -> (f64, f64) {
        let sign = if maximum { 1.0 } else { -1.0 };
        let f = |q: f64| sign * self.equilibrium_load(q).unwrap_or(f64::NEG_INFINITY);
        let (mut a, mut b) = (a.min(b), a.max(b));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let mut c = b - g * (b - a);
        let mut d = a + g * (b - a);
        for _ in 0..100 {
            if f(c) > f(d) {
                b = d;
            } else {
                a = c;
            }
            c = b - g * (b - a);
            d = a + g * (b - a);
        }
        let q = 0.5 * (a + b);
        (q, sign * f(q))
    }

    /// Rest state: the unloaded equilibrium nearest to the zero-moment angle, found by following the
    /// resistance down from the fold at which the first crease is at its zero-moment angle.
    pub fn rest_state(&self) -> Result<f64, StaticError> {
        let (qmin, qmax) = self.mech.q_range();
        // Bracket a root of R (= −Q at zero load) by scanning the whole range.
        let n = 2000;
        let mut best: Option<(f64, f64)> = None;
        let theta0 = self.law.zero_moment_theta();
        let mut prev = (qmin + 1e-9, self.generalized_force(qmin + 1e-9, 0.0).0);
        for i in 1..=n {
            let q = qmin + (qmax - qmin) * i as f64 / n as f64 - if i == n { 1e-9 } else { 0.0 };
            let f = self.generalized_force(q, 0.0).0;
            // A stable rest state: Q goes from positive to negative with increasing q.
            if prev.1 > 0.0 && f <= 0.0 {
                let root = self.refine_root(prev.0, q, 0.0);
                let pose = self.mech.pose(Jet::constant(root));
                let d = (pose.crease_angles[0].v - theta0).abs();
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((root, d));
                }
            }
            prev = (q, f);
        }
        best.map(|b| b.0).ok_or(StaticError::NoEquilibrium)
    }
}
