//! Contact of the two facets at a crease: a barrier that keeps the fold angle inside (0, 2π).
//!
//! A crease folded completely (θ = 0, or θ = 2π when folded the other way) has its facets
//! lying on each other. The measured law M(φ) ends there, and the fold angle's branch cut
//! ([`super::spring`]) sits there too: past it the facets would pass through each other and the
//! crease potential would jump. The facets' contact is modelled where it acts, at the crease,
//! as a barrier on the gap angle d = min(θ, 2π − θ) (the barrier of incremental potential
//! contact, Li et al. 2020, in the angle):
//!
//! ```text
//! V_c(d) = c · β(d / d̂),   β(s) = −(s − 1)² ln s  for 0 < s < 1,   0 for s ≥ 1,
//! ```
//!
//! C² at the edge of the zone d̂ (β, β′ and β″ vanish at s = 1) and infinite at d = 0, so an
//! energy-decreasing line search that never steps over the barrier (the solvers check each
//! trial with the model's admissibility test) keeps every crease from folding through itself.
//!
//! - The zone is d̂ = min(1°, θ0/2), θ0 the law's zero-moment angle: the barrier is silent in the
//!   rest state and wherever θ ≥ 1°, so the measured law is untouched there.
//! - The scale c makes the barrier's moment at half the zone equal to the law's moment scale
//!   M_s (the largest |M| of its samples): a crease pressed shut by moments of the law's size
//!   rests about d̂/2 from closing, and one pressed ten times harder at about d̂/20.
//!
//! The flexible model's crease springs carry it ([`super::CreaseLaw::moment_theta_with_contact`]),
//! and its energy is part of their crease energy (zero outside the zone). The rigid mechanisms
//! have a kinematic stop at folded flat instead.

use std::f64::consts::PI;

/// The largest zone d̂ (rad): 1°.
pub const MAX_ZONE: f64 = PI / 180.0;

/// β(s) = −(s − 1)² ln s and its first two derivatives, for 0 < s < 1.
fn beta(s: f64) -> (f64, f64, f64) {
    let (l, a) = (s.ln(), s - 1.0);
    (
        -a * a * l,
        -2.0 * a * l - a * a / s,
        -2.0 * l - 4.0 * a / s + a * a / (s * s),
    )
}

/// The contact barrier of one crease law's creases (per unit crease length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Zone d̂ (rad): the barrier acts where the gap angle is below it.
    pub zone: f64,
    /// Energy scale c (J/m).
    pub scale: f64,
}

impl Contact {
    /// The barrier of a law with zero-moment angle `theta0` (rad) and moment scale `moment`
    /// (N·m/m): zone min(1°, θ0/2) (1° where θ0 ≤ 0), moment `moment` at half the zone.
    pub fn for_law(theta0: f64, moment: f64) -> Contact {
        let zone = if theta0 > 0.0 {
            MAX_ZONE.min(0.5 * theta0)
        } else {
            MAX_ZONE
        };
        let scale = moment.abs().max(f64::MIN_POSITIVE) * zone / beta(0.5).1.abs();
        Contact { zone, scale }
    }

    /// The gap angle d = min(θ, 2π − θ) and dd/dθ (±1).
    fn gap(theta: f64) -> (f64, f64) {
        if theta <= PI {
            (theta, 1.0)
        } else {
            (2.0 * PI - theta, -1.0)
        }
    }

    /// Barrier energy per unit length (J/m) at fold angle θ; +∞ at and beyond closing.
    pub fn energy(&self, theta: f64) -> f64 {
        let (d, _) = Self::gap(theta);
        if d >= self.zone {
            0.0
        } else if d <= 0.0 {
            f64::INFINITY
        } else {
            self.scale * beta(d / self.zone).0
        }
    }

    /// Barrier moment dV/dθ (N·m/m) and its derivative d²V/dθ² at θ; zero outside the zone,
    /// infinite at closing.
    pub fn moment(&self, theta: f64) -> (f64, f64) {
        let (d, sign) = Self::gap(theta);
        if d >= self.zone {
            (0.0, 0.0)
        } else if d <= 0.0 {
            (-sign * f64::INFINITY, f64::INFINITY)
        } else {
            let (_, b1, b2) = beta(d / self.zone);
            (
                sign * self.scale * b1 / self.zone,
                self.scale * b2 / (self.zone * self.zone),
            )
        }
    }

    /// Whether θ is inside the zone (the facets touch).
    pub fn active(&self, theta: f64) -> bool {
        Self::gap(theta).0 < self.zone
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn barrier() -> Contact {
        Contact::for_law(9.4_f64.to_radians(), 0.6)
    }

    #[test]
    fn moment_and_stiffness_are_the_derivatives_of_the_energy() {
        let c = barrier();
        for &theta in &[1e-4, 2e-3, 8e-3, 0.0174, 2.0 * PI - 3e-3, 2.0 * PI - 1e-5] {
            let h = 1e-7 * c.zone;
            let fd = (c.energy(theta + h) - c.energy(theta - h)) / (2.0 * h);
            let (m, k) = c.moment(theta);
            assert!(
                (fd - m).abs() <= 1e-6 * m.abs().max(1e-12),
                "{theta}: {fd} vs {m}"
            );
            let fdk = (c.moment(theta + h).0 - c.moment(theta - h).0) / (2.0 * h);
            assert!(
                (fdk - k).abs() <= 1e-5 * k.abs().max(1e-9),
                "{theta}: {fdk} vs {k}"
            );
        }
    }

    #[test]
    fn silent_outside_the_zone_c2_at_its_edge_and_infinite_at_closing() {
        let c = barrier();
        assert_eq!(c.zone, MAX_ZONE);
        for &theta in &[MAX_ZONE, 0.1, PI, 2.0 * PI - 1.001 * MAX_ZONE] {
            assert_eq!(c.energy(theta), 0.0);
            assert_eq!(c.moment(theta), (0.0, 0.0));
        }
        // Approaching the edge from inside, energy, moment and stiffness all vanish.
        let inside = MAX_ZONE * (1.0 - 1e-4);
        let (m, k) = c.moment(inside);
        assert!(c.energy(inside) < 1e-10 * c.scale);
        assert!(m.abs() < 1e-6 && k.abs() < 1e-2 * c.scale / (c.zone * c.zone));
        // It pushes open on both sides, with a positive stiffness, and blows up at closing.
        assert!(c.moment(1e-3).0 < 0.0 && c.moment(2.0 * PI - 1e-3).0 > 0.0);
        assert!(c.moment(1e-3).1 > 0.0 && c.moment(2.0 * PI - 1e-3).1 > 0.0);
        assert_eq!(c.energy(0.0), f64::INFINITY);
        assert!(c.energy(1e-12) > 100.0 * c.energy(0.5 * c.zone));
        // The moment at half the zone is the law's scale.
        assert!((c.moment(0.5 * c.zone).0 + 0.6).abs() < 1e-12);
    }

    #[test]
    fn the_zone_stays_below_half_the_zero_moment_angle() {
        let c = Contact::for_law(0.01_f64.to_radians(), 0.6);
        assert!((c.zone - 0.005_f64.to_radians()).abs() < 1e-18);
        assert_eq!(c.energy(0.01_f64.to_radians()), 0.0);
        assert!((c.moment(0.5 * c.zone).0 + 0.6).abs() < 1e-12);
    }
}
