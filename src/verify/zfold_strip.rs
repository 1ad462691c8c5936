//! An independent reference for the Z-fold (issue 11): the same continuum reduced to one
//! dimension. A facet 50 mm wide along its crease and 25 mm across bends cylindrically, so each
//! facet is an elastica strip of bending stiffness D = Eh³/(12(1 − ν²)) per unit width (plane
//! strain across the width), from the crease (height z0 above the deployment plane Σ0) to the
//! loaded edge (in Σ0, free to rotate), pulled by q (N/m) along Σ0.
//!
//! Statics of one facet: by the mirror symmetry the crease carries no shear, so the force in the
//! strip is q along Σ0 everywhere and the bending moment at height z is m = q z; at the loaded
//! edge it is zero, at the crease it is the crease moment, q z0 = M(φ). With the tangent angle α
//! from Σ0 (α = φ − π/2 at the crease: φ = 90° is flat),
//!
//!   x' = (1 + ε) cos α,   z' = (1 + ε) sin α,   D α' = q z,     ε = q (1 − ν²)/(E h),
//!
//! over the reference length a (ε: the plane-strain membrane stretch; 0 for an inextensible
//! strip). Two solutions:
//! * [`Strip::solve`] shoots in φ (bisection on z(a; φ) = 0, RK4 in s). The tension confines the
//!   bending to a layer of width ℓ = √(D/q) next to the crease, and shooting amplifies errors by
//!   about e^{a/ℓ}: usable up to a/ℓ ≈ 20 (q ≈ 280 N/m here).
//! * [`Strip::solve_long`] for a ≫ ℓ (a/ℓ = 45 at the full load): the first integral of
//!   D α'' = q sin α (current arc length) with α' = 0 where the strip has turned into Σ0 gives
//!   M(φ)² = 2 D q (1 − sin φ), exact up to terms of order e^{−a/ℓ}, and the end of the strip at
//!   x(a) = (1 + ε) a − (2ℓ)(1 − cos(α0/2)).
//!
//! The deployment error d_e is z0 = M(φ)/q (z falls monotonically from the crease), and
//! ρ = x(a)/a.
//!
//! What it leaves out, which the plate model has: the facets' free edges at the ends of the
//! crease (the plate bends anticlastically there and the crease bows along its length), and the
//! discretization of the crease into node couples.

use crate::crease::law::bisect;
use crate::crease::CreaseLaw;

/// The strip's answer at one load.
#[derive(Clone, Copy, Debug)]
pub struct StripSolution {
    /// Unilateral crease angle φ (rad).
    pub phi: f64,
    /// Height of the crease above Σ0 (m): the deployment error d_e.
    pub d_e: f64,
    /// Deployment ratio x(a)/a.
    pub rho: f64,
}

/// Plate data of the strip.
#[derive(Clone, Copy, Debug)]
pub struct Strip {
    /// Facet length from the crease to the loaded edge (m).
    pub length: f64,
    pub young: f64,
    pub nu: f64,
    pub h: f64,
    /// Include the membrane stretch ε = q(1 − ν²)/(Eh).
    pub extensible: bool,
}

impl Strip {
    /// Bending stiffness per unit width (N·m), plane strain.
    pub fn bending_stiffness(&self) -> f64 {
        self.young * self.h.powi(3) / (12.0 * (1.0 - self.nu * self.nu))
    }

    /// The membrane stretch ε = q(1 − ν²)/(Eh) under q (0 for an inextensible strip).
    fn strain(&self, q: f64) -> f64 {
        if self.extensible {
            q * (1.0 - self.nu * self.nu) / (self.young * self.h)
        } else {
            0.0
        }
    }

    /// (x(a), the shooting residual, z0) of the strip leaving the crease at φ under q, with
    /// `steps` RK4 steps: the residual is z(a), or the signed length left where the strip
    /// crossed Σ0 (negative) or turned up above it (positive) before its end.
    fn shoot(&self, law: &CreaseLaw, q: f64, phi: f64, steps: usize) -> (f64, f64, f64) {
        let d = self.bending_stiffness();
        let stretch = 1.0 + self.strain(q);
        let z0 = law.eval(phi).0 / q;
        let f = |y: [f64; 3]| -> [f64; 3] {
            [stretch * y[2].cos(), stretch * y[2].sin(), q * y[1] / d]
        };
        let mut y = [0.0, z0, phi - std::f64::consts::FRAC_PI_2];
        let ds = self.length / steps as f64;
        for k in 0..steps {
            // The physical branch falls monotonically into Σ0: crossing it early means φ is too
            // small, turning up above it means φ is too large (the strip would curl over).
            let left = self.length * (steps - k) as f64 / steps as f64;
            // The rest of the strip lies in Σ0 (to e^{-a/ℓ}): its length counts in x.
            if y[1] < 0.0 {
                return (y[0] + stretch * left, -left, z0);
            }
            if y[2] > 0.0 {
                return (y[0] + stretch * left, y[1] + left, z0);
            }
            let k1 = f(y);
            let k2 = f(std::array::from_fn(|i| y[i] + 0.5 * ds * k1[i]));
            let k3 = f(std::array::from_fn(|i| y[i] + 0.5 * ds * k2[i]));
            let k4 = f(std::array::from_fn(|i| y[i] + ds * k3[i]));
            for i in 0..3 {
                y[i] += ds / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        (y[0], y[1], z0)
    }

    /// φ, d_e and ρ under the edge load q (N/m), or None when z(a; φ) has no sign change between
    /// the zero-moment angle and flat.
    pub fn solve(&self, law: &CreaseLaw, q: f64, steps: usize) -> Option<StripSolution> {
        let g = |phi: f64| self.shoot(law, q, phi, steps).1;
        let phi = bisect(
            g,
            law.zero_moment_phi() + 1e-9,
            std::f64::consts::FRAC_PI_2,
            1e-14,
        )?;
        let (x, _, z0) = self.shoot(law, q, phi, steps);
        Some(StripSolution {
            phi,
            d_e: z0,
            rho: x / self.length,
        })
    }

    /// The long-strip solution (a ≫ √(D/q)): φ from M(φ)² = 2Dq(1 − sin φ) by bisection.
    pub fn solve_long(&self, law: &CreaseLaw, q: f64) -> Option<StripSolution> {
        let d = self.bending_stiffness();
        let g = |phi: f64| {
            let m = law.eval(phi).0;
            m * m - 2.0 * d * q * (1.0 - phi.sin())
        };
        let phi = bisect(g, law.zero_moment_phi(), std::f64::consts::FRAC_PI_2, 1e-14)?;
        let eps = self.strain(q);
        let ell = (d / q).sqrt();
        let alpha0 = std::f64::consts::FRAC_PI_2 - phi;
        Some(StripSolution {
            phi,
            d_e: law.eval(phi).0 / q,
            rho: (1.0 + eps) - 2.0 * ell * (1.0 - (0.5 * alpha0).cos()) / self.length,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strip(extensible: bool) -> Strip {
        Strip {
            length: 0.025,
            young: 4.8e9,
            nu: 0.3,
            h: 100e-6,
            extensible,
        }
    }

    /// A stiff strip stays straight: the rigid Z-fold's moment balance M(φ) = q a cos φ.
    #[test]
    fn a_stiff_strip_is_the_rigid_z_fold() {
        let law = CreaseLaw::default_law();
        let mut s = strip(false);
        s.young *= 1e12;
        for q in [20.0, 100.0, 1460.0] {
            let sol = s.solve(&law, q, 400).unwrap();
            let balance = law.eval(sol.phi).0 - q * s.length * sol.phi.cos();
            println!(
                "q = {q}: phi = {:.6} deg, M - q a cos(phi) = {balance:.3e}",
                sol.phi.to_degrees()
            );
            assert!(balance.abs() < 1e-6 * law.eval(sol.phi).0.abs().max(1e-3));
            assert!((sol.rho - sol.phi.sin()).abs() < 1e-6);
        }
    }

    /// RK4 converges at fourth order in the step.
    #[test]
    fn the_strip_converges_at_fourth_order() {
        let law = CreaseLaw::default_law();
        let s = strip(true);
        let phi = |n| s.solve(&law, 100.0, n).unwrap().phi;
        let (a, b, c) = (phi(100), phi(200), phi(400));
        let order = ((a - b) / (b - c)).log2();
        println!(
            "phi = {:.9}, {:.9}, {:.9} deg: observed order {order:.2}",
            a.to_degrees(),
            b.to_degrees(),
            c.to_degrees()
        );
        assert!(order > 3.5 && order < 4.5, "{order}");
    }
}

#[cfg(test)]
mod long_tests {
    use super::*;

    /// Where both apply (a/ℓ = 12 at q = 100 N/m) the shooting and the long-strip formula agree
    /// to about e^{−a/ℓ}; at the full load the formula's φ is a root of its equation.
    #[test]
    fn the_long_strip_formula_matches_the_shooting() {
        let law = CreaseLaw::default_law();
        let s = Strip {
            length: 0.025,
            young: 4.8e9,
            nu: 0.3,
            h: 100e-6,
            extensible: false,
        };
        for q in [100.0, 200.0] {
            let a = s.solve(&law, q, 4000).unwrap();
            let b = s.solve_long(&law, q).unwrap();
            let ratio = s.length / (s.bending_stiffness() / q).sqrt();
            println!(
                "q = {q}: a/l = {ratio:.1}; phi shooting {:.8} deg, long strip {:.8} deg; d_e {:.6e} / {:.6e} m; rho {:.8} / {:.8}",
                a.phi.to_degrees(), b.phi.to_degrees(), a.d_e, b.d_e, a.rho, b.rho
            );
            assert!((a.phi - b.phi).abs() < 1e-6, "{} {}", a.phi, b.phi);
            assert!((a.rho - b.rho).abs() < 1e-6);
        }
        let full = s.solve_long(&law, 1460.0).unwrap();
        let m = law.eval(full.phi).0;
        let d = s.bending_stiffness();
        assert!((m * m - 2.0 * d * 1460.0 * (1.0 - full.phi.sin())).abs() < 1e-12);
        println!(
            "q = 1460: phi = {:.4} deg, d_e = {:.4} mm, rho = {:.5}",
            full.phi.to_degrees(),
            1e3 * full.d_e,
            full.rho
        );
    }
}
