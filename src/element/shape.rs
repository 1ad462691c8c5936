//! Shape functions of the 4-node, 36-DOF ANCF thin plate element.
//!
//! Each position component is interpolated with the 12-term incomplete
//! bicubic (Adini / ACM) polynomial basis
//!
//! ```text
//! m(ξ,η) = {1, ξ, η, ξ², ξη, η², ξ³, ξ²η, ξη², η³, ξ³η, ξη³}
//! ```
//!
//! and `r(ξ,η) = Σ_k S_k(ξ,η) e_k` with `k = 3·(node) + kind`, where kind
//! 0 = position, 1 = x-gradient `r_x`, 2 = y-gradient `r_y` (see
//! [`crate::element`] for the node diagram). The oblique material
//! coordinates are `x = a ξ`, `y = b η`, so a nodal gradient DOF is
//! `r_x = (1/a) ∂r/∂ξ` and `r_y = (1/b) ∂r/∂η`; the skew angle does not enter
//! the shape functions at all (it only enters the strain measures).
//!
//! The coefficients are obtained by inverting the 12×12 nodal interpolation
//! matrix once at construction; this avoids error-prone closed forms and makes
//! unisolvence an explicit, checked property.

use nalgebra::{SMatrix, SVector};

/// 12-vector of scalar shape-function values (one entry per scalar DOF kind).
pub type Shape12 = SVector<f64, 12>;

/// Parametric coordinates of the element nodes 1..4.
pub const NODE_XI_ETA: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];

/// Exponents `(i, j)` of the monomials `ξ^i η^j` of the basis.
const EXPONENTS: [(i32, i32); 12] = [
    (0, 0),
    (1, 0),
    (0, 1),
    (2, 0),
    (1, 1),
    (0, 2),
    (3, 0),
    (2, 1),
    (1, 2),
    (0, 3),
    (3, 1),
    (1, 3),
];

/// Shape functions and their material-coordinate derivatives at one point.
///
/// All derivatives are with respect to the oblique arc-length coordinates
/// `x = a ξ`, `y = b η` (not ξ, η).
#[derive(Clone, Copy, Debug)]
pub struct ShapeDerivatives {
    /// `S_k`
    pub n: Shape12,
    /// `∂S_k/∂x`
    pub x: Shape12,
    /// `∂S_k/∂y`
    pub y: Shape12,
    /// `∂²S_k/∂x²`
    pub xx: Shape12,
    /// `∂²S_k/∂y²`
    pub yy: Shape12,
    /// `∂²S_k/∂x∂y`
    pub xy: Shape12,
}

/// Scalar shape functions of an element with edge lengths `a`, `b`.
#[derive(Clone, Copy, Debug)]
pub struct ShapeFunctions {
    a: f64,
    b: f64,
    /// `S(ξ,η) = C m(ξ,η)`, i.e. `C = A⁻ᵀ` with `A` the interpolation matrix.
    coef: SMatrix<f64, 12, 12>,
}

/// `∂^p/∂ξ^p ∂^q/∂η^q` of every basis monomial at `(ξ, η)`.
fn monomials(xi: f64, eta: f64, p: i32, q: i32) -> Shape12 {
    let mut m = Shape12::zeros();
    for (k, &(i, j)) in EXPONENTS.iter().enumerate() {
        if i < p || j < q {
            continue;
        }
        let fi: f64 = (0..p).map(|s| (i - s) as f64).product();
        let fj: f64 = (0..q).map(|s| (j - s) as f64).product();
        m[k] = fi * fj * xi.powi(i - p) * eta.powi(j - q);
    }
    m
}

impl ShapeFunctions {
    /// Builds the shape functions for edge lengths `a = |A|`, `b = |B|`.
    ///
    /// # Panics
    /// If `a` or `b` is not positive (the interpolation matrix would be singular).
    pub fn new(a: f64, b: f64) -> Self {
        assert!(a > 0.0 && b > 0.0, "edge lengths must be positive");
        // Row = DOF functional (value, (1/a)∂ξ, (1/b)∂η at each node), column = monomial.
        let mut interp = SMatrix::<f64, 12, 12>::zeros();
        for (node, &(xi, eta)) in NODE_XI_ETA.iter().enumerate() {
            let v = monomials(xi, eta, 0, 0);
            let dx = monomials(xi, eta, 1, 0) / a;
            let dy = monomials(xi, eta, 0, 1) / b;
            interp.set_row(3 * node, &v.transpose());
            interp.set_row(3 * node + 1, &dx.transpose());
            interp.set_row(3 * node + 2, &dy.transpose());
        }
        let inv = interp
            .try_inverse()
            .expect("Adini interpolation matrix is unisolvent for a, b > 0");
        ShapeFunctions {
            a,
            b,
            coef: inv.transpose(),
        }
    }

    /// Edge length `a` (material x-direction).
    pub fn a(&self) -> f64 {
        self.a
    }

    /// Edge length `b` (material y-direction).
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Values `S_k(ξ, η)`.
    pub fn values(&self, xi: f64, eta: f64) -> Shape12 {
        self.coef * monomials(xi, eta, 0, 0)
    }

    /// Values and first/second derivatives w.r.t. the material coordinates.
    pub fn eval(&self, xi: f64, eta: f64) -> ShapeDerivatives {
        let (a, b) = (self.a, self.b);
        let c = &self.coef;
        ShapeDerivatives {
            n: c * monomials(xi, eta, 0, 0),
            x: c * monomials(xi, eta, 1, 0) / a,
            y: c * monomials(xi, eta, 0, 1) / b,
            xx: c * monomials(xi, eta, 2, 0) / (a * a),
            yy: c * monomials(xi, eta, 0, 2) / (b * b),
            xy: c * monomials(xi, eta, 1, 1) / (a * b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    struct XorShift(u64);
    impl XorShift {
        fn next_f64(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next_f64()
        }
    }

    #[test]
    fn nodal_interpolation_property() {
        let s = ShapeFunctions::new(1.3, 0.7);
        for (node, &(xi, eta)) in NODE_XI_ETA.iter().enumerate() {
            let d = s.eval(xi, eta);
            for k in 0..12 {
                let kr = |kind: usize| if k == 3 * node + kind { 1.0 } else { 0.0 };
                assert!((d.n[k] - kr(0)).abs() < 1e-12);
                assert!((d.x[k] - kr(1)).abs() < 1e-12);
                assert!((d.y[k] - kr(2)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn partition_of_unity() {
        let mut rng = XorShift(0x9E3779B97F4A7C15);
        let s = ShapeFunctions::new(0.8, 1.9);
        for _ in 0..50 {
            let (xi, eta) = (rng.next_f64(), rng.next_f64());
            let d = s.eval(xi, eta);
            let sum: f64 = (0..4).map(|n| d.n[3 * n]).sum();
            assert!((sum - 1.0).abs() < 1e-13, "sum = {sum}");
            // Derivatives of the partition of unity vanish.
            for t in [&d.x, &d.y, &d.xx, &d.yy, &d.xy] {
                let ds: f64 = (0..4).map(|n| t[3 * n]).sum();
                assert!(ds.abs() < 1e-11, "derivative sum = {ds}");
            }
        }
    }

    #[test]
    fn reproduces_linear_fields_on_skewed_elements() {
        let mut rng = XorShift(12345);
        for &alpha_deg in &[90.0f64, 76.0, 104.0, 60.0] {
            let alpha = alpha_deg.to_radians();
            let (a, b) = (rng.range(0.5, 2.0), rng.range(0.5, 2.0));
            let s = ShapeFunctions::new(a, b);
            let rv = |rng: &mut XorShift| {
                Vector3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            };
            // A spatial affine field r(P) = c + G P sampled on a skewed element
            // whose edges are Â (along x) and B̂ (along y) at angle α: in the
            // oblique coordinates it is c + (GÂ) x + (GB̂) y.
            let c = rv(&mut rng);
            let g = nalgebra::Matrix3::from_fn(|_, _| rng.range(-1.0, 1.0));
            let ahat = Vector3::x();
            let bhat = Vector3::new(alpha.cos(), alpha.sin(), 0.0);
            let (gx, gy) = (g * ahat, g * bhat);
            let mut e = [Vector3::zeros(); 12];
            for (node, &(xi, eta)) in NODE_XI_ETA.iter().enumerate() {
                e[3 * node] = c + gx * (a * xi) + gy * (b * eta);
                e[3 * node + 1] = gx;
                e[3 * node + 2] = gy;
            }
            for _ in 0..20 {
                let (xi, eta) = (rng.next_f64(), rng.next_f64());
                let d = s.eval(xi, eta);
                let field =
                    |t: &Shape12| (0..12).fold(Vector3::zeros(), |acc, k| acc + e[k] * t[k]);
                let exact = c + gx * (a * xi) + gy * (b * eta);
                assert!((field(&d.n) - exact).norm() < 1e-12);
                assert!((field(&d.x) - gx).norm() < 1e-11);
                assert!((field(&d.y) - gy).norm() < 1e-11);
                assert!(field(&d.xx).norm() < 1e-10);
                assert!(field(&d.yy).norm() < 1e-10);
                assert!(field(&d.xy).norm() < 1e-10);
            }
        }
    }

    #[test]
    fn derivative_tables_match_finite_differences() {
        let mut rng = XorShift(777);
        let (a, b) = (1.7, 0.6);
        let s = ShapeFunctions::new(a, b);
        let h = 1e-5;
        for _ in 0..20 {
            let (xi, eta) = (rng.range(0.1, 0.9), rng.range(0.1, 0.9));
            let d = s.eval(xi, eta);
            // Steps in x = aξ and y = bη.
            let (dxi, deta) = (h / a, h / b);
            let fx = (s.eval(xi + dxi, eta).n - s.eval(xi - dxi, eta).n) / (2.0 * h);
            let fy = (s.eval(xi, eta + deta).n - s.eval(xi, eta - deta).n) / (2.0 * h);
            let fxx = (s.eval(xi + dxi, eta).x - s.eval(xi - dxi, eta).x) / (2.0 * h);
            let fyy = (s.eval(xi, eta + deta).y - s.eval(xi, eta - deta).y) / (2.0 * h);
            let fxy = (s.eval(xi, eta + deta).x - s.eval(xi, eta - deta).x) / (2.0 * h);
            let fyx = (s.eval(xi + dxi, eta).y - s.eval(xi - dxi, eta).y) / (2.0 * h);
            let rel = |num: &Shape12, ana: &Shape12| (num - ana).norm() / ana.norm().max(1e-300);
            assert!(rel(&fx, &d.x) < 1e-8, "x {}", rel(&fx, &d.x));
            assert!(rel(&fy, &d.y) < 1e-8, "y {}", rel(&fy, &d.y));
            assert!(rel(&fxx, &d.xx) < 1e-8, "xx {}", rel(&fxx, &d.xx));
            assert!(rel(&fyy, &d.yy) < 1e-8, "yy {}", rel(&fyy, &d.yy));
            assert!(rel(&fxy, &d.xy) < 1e-8, "xy {}", rel(&fxy, &d.xy));
            assert!(rel(&fyx, &d.xy) < 1e-8, "yx {}", rel(&fyx, &d.xy));
            // Values themselves against a direct check of the basis.
            let v = s.values(xi, eta);
            assert!((v - d.n).norm() < 1e-15);
        }
    }
}
