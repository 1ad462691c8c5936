//! The Dufva–Shabana ANCF thin plate element on a parallelogram.
//!
//! # Strain measures
//!
//! With `r_x, r_y, r_xx, r_yy, r_xy` the material derivatives of the position
//! field in the oblique coordinates `(x, y)` (see [`crate::element`]):
//!
//! * covariant Green–Lagrange membrane strain
//!   `E_ab = ½ (r_a·r_b − r0_a·r0_b)`, `a, b ∈ {x, y}`;
//! * covariant curvature change `b_ab = r_ab·n̂ − r0_ab·n̂0` with
//!   `n̂ = (r_x × r_y)/|r_x × r_y|` taken from the *current* gradients
//!   (this is Eq. 18 of Dufva & Shabana 2005 with the typo fixed).
//!
//! Both covariant tensors are pulled to an orthonormal in-plane material
//! frame (`e1 = Â`, `e2 ⊥ e1` in the plane of `A`, `B`) with
//! `J = ∂(x,y)/∂(X1,X2) = [[1, −cot α], [0, 1/sin α]]`, `T_orth = Jᵀ T J`,
//! and written in Voigt form `ε = [E11, E22, 2E12]`, `κ = [b11, b22, 2b12]`.
//! Because the map from the covariant triple `t = [T_xx, T_yy, T_xy]` to the
//! orthonormal Voigt vector is a constant 3×3 matrix `P`, the element works
//! internally with `t` and the pulled-back plane-stress matrices
//! `D_m = h PᵀDP`, `D_b = h³/12 PᵀDP`.
//!
//! # Energy
//!
//! `U = ∫_A0 ( h/2 εᵀDε + h³/24 κᵀDκ ) dA0`, `dA0 = a b sin α dξ dη`,
//! with `D` the plane-stress matrix. At a Gauss point the energy density
//! depends on `g = (r_x, r_y, r_xx, r_yy, r_xy) ∈ R¹⁵`, each block linear in
//! `e` through a scalar shape-derivative row: `g_p = Σ_k s_p[k] e_k`. Hence
//! `Q = Σ w Bᵀ ∂W/∂g` and `K = Σ w Bᵀ (∂²W/∂g²) B` with `B = s ⊗ I₃`; the
//! Kronecker structure is used directly (3×3 blocks) instead of forming `B`.

// Index loops mirror the block/tensor index notation of the formulas above.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::lanes::{self, GaussLanes};
use super::quadrature::gauss_legendre_01;
use super::shape::{Shape12, ShapeFunctions, NODE_XI_ETA};

/// Element coordinate vector (36).
pub type Vec36 = SVector<f64, 36>;
/// Element matrix (36×36).
pub type Mat36 = SMatrix<f64, 36, 36>;

/// Linear-elastic, isotropic plate material (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateMaterial {
    /// Young's modulus `E` in Pa.
    pub young: f64,
    /// Poisson's ratio `ν` (dimensionless).
    pub poisson: f64,
    /// Plate thickness `h` in m.
    pub thickness: f64,
    /// Mass density `ρ` in kg/m³.
    pub density: f64,
}

impl Default for PlateMaterial {
    /// A 100 µm polyimide-like film: E = 4.8 GPa, ν = 0.3, h = 100 µm, ρ = 1420 kg/m³.
    fn default() -> Self {
        PlateMaterial {
            young: 4.8e9,
            poisson: 0.3,
            thickness: 100e-6,
            density: 1420.0,
        }
    }
}

impl PlateMaterial {
    /// Plane-stress matrix `D = E/(1−ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1−ν)/2]]` (Pa),
    /// acting on engineering Voigt strains `[ε11, ε22, γ12]`.
    pub fn plane_stress(&self) -> Matrix3<f64> {
        let nu = self.poisson;
        let f = self.young / (1.0 - nu * nu);
        Matrix3::new(
            f,
            f * nu,
            0.0,
            f * nu,
            f,
            0.0,
            0.0,
            0.0,
            f * 0.5 * (1.0 - nu),
        )
    }

    /// Bending stiffness `E h³ / (12 (1 − ν²))` in N·m.
    pub fn flexural_rigidity(&self) -> f64 {
        let h = self.thickness;
        self.young * h * h * h / (12.0 * (1.0 - self.poisson * self.poisson))
    }
}

/// Which instruction-set variant of the element kernels runs.
#[cfg(target_arch = "x86_64")]
mod simd {
    /// Whether the AVX2 kernels run: the CPU has AVX2 and FMA (std caches the detection), and
    /// `MEMBRANE_PORTABLE_KERNELS` is not set. That variable selects the portable kernels (the
    /// same results, bit for bit) for tools that do not decode every AVX instruction, such as
    /// valgrind 3.19; it is read once per process.
    #[inline]
    pub fn avx2_fma() -> bool {
        static PORTABLE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        let portable =
            *PORTABLE.get_or_init(|| std::env::var_os("MEMBRANE_PORTABLE_KERNELS").is_some());
        !portable
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
    }
}

/// Gauss–Legendre orders (points per parameter direction).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Quadrature {
    /// Points per direction for energy, force, tangent and Gauss-point stresses.
    ///
    /// Default 5: the integrand is rational in `e` through `n̂ = c/|c|`, so no
    /// finite rule is exact in the nonlinear range. In the flat linear limit
    /// the bending integrand (products of `S_xy`, degree 2 per direction) and the
    /// membrane integrand (products of `S_x`, up to degree 3 in η) are exact
    /// with 4 points; 5 points leave margin for the nonlinear terms and match
    /// the reference implementation this element is validated against.
    pub stiffness: usize,
    /// Points per direction for the mass matrix and the consistent loads.
    ///
    /// Default 4: `S` is bicubic, so `SᵀS` is of degree 6 per direction and the
    /// parallelogram Jacobian is constant; a 4-point rule (exact to degree 7)
    /// integrates the mass matrix exactly.
    pub mass: usize,
}

impl Default for Quadrature {
    fn default() -> Self {
        Quadrature {
            stiffness: 5,
            mass: 4,
        }
    }
}

/// The bending strain measure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Curvature {
    /// `b_ab = r_ab·n̂ − r0_ab·n̂0`, the change of the second fundamental form: Eq. 18 of the
    /// paper (and of Dufva & Shabana 2005), the Koiter/Kirchhoff–Love bending strain. Default.
    #[default]
    SecondFundamentalForm,
    /// `b_xx/|r_x|`, `b_yy/|r_y|`, `b_xy/√(|r_x||r_y|)` (each minus its reference value): the
    /// measure of Exudyn 1.13.6's `ObjectANCFThinPlate` (identified by probing its curvature
    /// output and forces on stretched fields). The two agree where the mid-surface is not
    /// stretched and part where it is (the falling plate pendulum, membrane strains ~20%).
    StretchNormalized,
}

/// Precomputed data of one stiffness Gauss point.
#[derive(Clone, Copy, Debug)]
struct GaussPoint {
    xi: f64,
    eta: f64,
    /// Quadrature weight times `a b sin α`.
    weight: f64,
    /// Rows `S_x, S_y, S_xx, S_yy, S_xy`.
    d: [Shape12; 5],
    /// Reference `½[r0x·r0x, r0y·r0y, r0x·r0y]`.
    t0: Vector3<f64>,
    /// Reference `[r0xx·n̂0, r0yy·n̂0, r0xy·n̂0]`.
    k0: Vector3<f64>,
}

/// Scratch of [`ThinPlate::force_and_tangent_with`]: the stacked right factor and the product.
/// Workspace, reusable across elements of any quadrature order.
#[derive(Clone, Debug, Default)]
pub struct PlateScratch {
    t: Vec<f64>,
    k: Vec<f64>,
}

/// Hessian of the energy density with respect to `g` in 3×3 blocks.
type Hess15 = [[Matrix3<f64>; 5]; 5];

/// The Dufva–Shabana thin plate element (4 nodes, 36 coordinates).
#[derive(Clone, Debug)]
pub struct ThinPlate {
    a: f64,
    b: f64,
    alpha: f64,
    e0: Vec36,
    material: PlateMaterial,
    quad: Quadrature,
    curvature: Curvature,
    shape: ShapeFunctions,
    /// Covariant `[T_xx, T_yy, T_xy]` → orthonormal Voigt `[T11, T22, 2T12]`.
    to_voigt: Matrix3<f64>,
    d_plane: Matrix3<f64>,
    d_mem: Matrix3<f64>,
    d_bend: Matrix3<f64>,
    gauss: Vec<GaussPoint>,
    /// The same points by four, for the energy and force ([`lanes`]).
    lanes: Vec<GaussLanes>,
    /// The derivative rows of all stiffness Gauss points, 5·n_gauss × 12 column-major: row
    /// `5g + p` is row `p` of Gauss point `g` (the right factor of the tangent's product).
    s_rows: Vec<f64>,
    /// Scalar mass matrix; the full one is `mass12 ⊗ I₃`.
    mass12: SMatrix<f64, 12, 12>,
    /// `(weight · dA0, S)` at the mass/load Gauss points.
    load_points: Vec<(f64, Shape12)>,
    /// 1D rule for edge loads (same order as the mass rule, at least 2).
    edge_rule: (Vec<f64>, Vec<f64>),
}

/// `[1/l_x, 1/l_y, (l_x l_y)^(−1/2)]` of [`Curvature::StretchNormalized`].
#[inline(always)]
fn stretch_factors(lx: f64, ly: f64) -> [f64; 3] {
    [1.0 / lx, 1.0 / ly, 1.0 / (lx * ly).sqrt()]
}

/// `[u]×`, so that `[u]× v = u × v`.
#[inline(always)]
fn skew(u: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0)
}

/// `Σ_k s[k] e_k` for the 3-vectors `e_k = e[3k..3k+3]`.
#[inline(always)]
fn gather(e: &Vec36, s: &Shape12) -> Vector3<f64> {
    let mut r = Vector3::zeros();
    for k in 0..12 {
        r += e.fixed_rows::<3>(3 * k) * s[k];
    }
    r
}

/// Adds one Gauss point's share `w Σ_p s_p[k] ∂W/∂g_p` of the elastic force (node k's 3-block).
#[inline(always)]
fn add_gauss_force(force: &mut Vec36, grad: &[Vector3<f64>; 5], d: &[Shape12; 5], w: f64) {
    for k in 0..12 {
        let mut f = Vector3::zeros();
        for p in 0..5 {
            f += grad[p] * d[p][k];
        }
        let mut dst = force.fixed_rows_mut::<3>(3 * k);
        dst += f * w;
    }
}

/// Flat, stress-free reference of a parallelogram with corner `origin` and
/// edges `edge_a` (node 1 → 2) and `edge_b` (node 1 → 4), anywhere in 3D.
///
/// Returns `(a, b, alpha, e0)` ready for [`ThinPlate::new`]: nodal positions
/// at the corners and gradients `r_x = Â`, `r_y = B̂` at every node.
pub fn flat_reference(
    origin: Vector3<f64>,
    edge_a: Vector3<f64>,
    edge_b: Vector3<f64>,
) -> (f64, f64, f64, Vec36) {
    let (a, b) = (edge_a.norm(), edge_b.norm());
    let (ah, bh) = (edge_a / a, edge_b / b);
    let alpha = ah.dot(&bh).clamp(-1.0, 1.0).acos();
    let mut e0 = Vec36::zeros();
    for (node, &(xi, eta)) in NODE_XI_ETA.iter().enumerate() {
        let p = origin + edge_a * xi + edge_b * eta;
        e0.fixed_rows_mut::<3>(9 * node).copy_from(&p);
        e0.fixed_rows_mut::<3>(9 * node + 3).copy_from(&ah);
        e0.fixed_rows_mut::<3>(9 * node + 6).copy_from(&bh);
    }
    (a, b, alpha, e0)
}

impl ThinPlate {
    /// Builds an element with edge lengths `a`, `b` (m), skew angle `alpha`
    /// (rad, between edges A and B, `π/2` for rectangles) and reference
    /// nodal coordinates `e0` (the stress-free state; e.g. from
    /// [`flat_reference`], but curved references are allowed).
    ///
    /// All shape-derivative tables, reference strains and the mass matrix
    /// are computed here so that force and tangent evaluation never allocate.
    ///
    /// # Panics
    /// If `a`, `b` are not positive, `alpha ∉ (0, π)`, a quadrature order is
    /// zero, or the reference is degenerate (`r0_x ∥ r0_y` at a Gauss point).
    pub fn new(
        a: f64,
        b: f64,
        alpha: f64,
        e0: &Vec36,
        material: PlateMaterial,
        quad: Quadrature,
    ) -> ThinPlate {
        assert!(a > 0.0 && b > 0.0, "edge lengths must be positive");
        assert!(
            alpha > 0.0 && alpha < std::f64::consts::PI,
            "skew angle must lie in (0, π)"
        );
        assert!(
            quad.stiffness > 0 && quad.mass > 0,
            "quadrature orders must be >= 1"
        );
        let shape = ShapeFunctions::new(a, b);
        let (s, c) = alpha.sin_cos();
        let cot = c / s;
        // Rows: E11 = T_xx; E22 = cot² T_xx + T_yy/sin² − 2 cot/sin T_xy;
        // 2E12 = −2 cot T_xx + 2/sin T_xy (from Jᵀ T J).
        #[rustfmt::skip]
        let to_voigt = Matrix3::new(
            1.0, 0.0, 0.0,
            cot * cot, 1.0 / (s * s), -2.0 * cot / s,
            -2.0 * cot, 0.0, 2.0 / s,
        );
        let d_plane = material.plane_stress();
        let pdp = to_voigt.transpose() * d_plane * to_voigt;
        let h = material.thickness;
        let d_mem = pdp * h;
        let d_bend = pdp * (h * h * h / 12.0);
        let jac = a * b * s;

        let (xs, ws) = gauss_legendre_01(quad.stiffness);
        let mut gauss = Vec::with_capacity(xs.len() * xs.len());
        for (i, &xi) in xs.iter().enumerate() {
            for (j, &eta) in xs.iter().enumerate() {
                let sd = shape.eval(xi, eta);
                let d = [sd.x, sd.y, sd.xx, sd.yy, sd.xy];
                let (t0, k0) = Self::covariant_raw(
                    Curvature::default(),
                    e0,
                    &d,
                    &Vector3::zeros(),
                    &Vector3::zeros(),
                );
                gauss.push(GaussPoint {
                    xi,
                    eta,
                    weight: ws[i] * ws[j] * jac,
                    d,
                    t0,
                    k0,
                });
            }
        }

        let (xm, wm) = gauss_legendre_01(quad.mass);
        let mut mass12 = SMatrix::<f64, 12, 12>::zeros();
        let mut load_points = Vec::with_capacity(xm.len() * xm.len());
        for (i, &xi) in xm.iter().enumerate() {
            for (j, &eta) in xm.iter().enumerate() {
                let n = shape.values(xi, eta);
                let w = wm[i] * wm[j] * jac;
                mass12 += n * n.transpose() * (w * material.density * h);
                load_points.push((w, n));
            }
        }

        let nr = 5 * gauss.len();
        let mut s_rows = vec![0.0; 12 * nr];
        for (gi, gp) in gauss.iter().enumerate() {
            for (p, row) in gp.d.iter().enumerate() {
                for k in 0..12 {
                    s_rows[5 * gi + p + nr * k] = row[k];
                }
            }
        }
        ThinPlate {
            lanes: Self::group(&gauss),
            s_rows,
            a,
            b,
            alpha,
            e0: *e0,
            material,
            quad,
            curvature: Curvature::default(),
            shape,
            to_voigt,
            d_plane,
            d_mem,
            d_bend,
            gauss,
            mass12,
            load_points,
            edge_rule: gauss_legendre_01(quad.mass.max(2)),
        }
    }

    /// The same element with the bending strain measure `curvature` (the reference
    /// curvatures are recomputed with it).
    pub fn with_curvature(mut self, curvature: Curvature) -> ThinPlate {
        self.curvature = curvature;
        let z = Vector3::zeros();
        for gp in &mut self.gauss {
            gp.k0 = Self::covariant_raw(curvature, &self.e0, &gp.d, &z, &z).1;
        }
        self.lanes = Self::group(&self.gauss);
        self
    }

    fn group(gauss: &[GaussPoint]) -> Vec<GaussLanes> {
        let points: Vec<lanes::PointData> = gauss
            .iter()
            .map(|gp| (gp.weight, &gp.d, gp.t0, gp.k0))
            .collect();
        lanes::group(&points)
    }
    /// The bending strain measure.
    pub fn curvature(&self) -> Curvature {
        self.curvature
    }
    /// Edge length `a = |A|` (m).
    pub fn a(&self) -> f64 {
        self.a
    }
    /// Edge length `b = |B|` (m).
    pub fn b(&self) -> f64 {
        self.b
    }
    /// Skew angle `α` (rad).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// Reference nodal coordinates `e0`.
    pub fn reference(&self) -> &Vec36 {
        &self.e0
    }
    /// Material data.
    pub fn material(&self) -> &PlateMaterial {
        &self.material
    }
    /// Quadrature orders.
    pub fn quadrature(&self) -> Quadrature {
        self.quad
    }
    /// Scalar shape functions of this element.
    pub fn shape(&self) -> &ShapeFunctions {
        &self.shape
    }
    /// Reference area `a b sin α` (m²).
    pub fn area(&self) -> f64 {
        self.a * self.b * self.alpha.sin()
    }

    /// Covariant membrane triple `½[r_x·r_x, r_y·r_y, r_x·r_y] − t0` and
    /// curvature triple `[r_xx·n̂, r_yy·n̂, r_xy·n̂] − k0` (each term divided by the stretches
    /// for [`Curvature::StretchNormalized`]) from derivative rows `d`.
    fn covariant_raw(
        curvature: Curvature,
        e: &Vec36,
        d: &[Shape12; 5],
        t0: &Vector3<f64>,
        k0: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let g = [
            gather(e, &d[0]),
            gather(e, &d[1]),
            gather(e, &d[2]),
            gather(e, &d[3]),
            gather(e, &d[4]),
        ];
        let c = g[0].cross(&g[1]);
        // A degenerate configuration (r_x parallel to r_y, or non-finite coordinates) has no
        // normal: its curvatures are NaN, which the callers see as a failed evaluation.
        let cn = c.norm();
        let n = if cn > 0.0 {
            c / cn
        } else {
            Vector3::repeat(f64::NAN)
        };
        let t = Vector3::new(
            0.5 * g[0].dot(&g[0]),
            0.5 * g[1].dot(&g[1]),
            0.5 * g[0].dot(&g[1]),
        ) - t0;
        let f = match curvature {
            Curvature::SecondFundamentalForm => [1.0; 3],
            Curvature::StretchNormalized => stretch_factors(g[0].norm(), g[1].norm()),
        };
        let k = Vector3::new(
            f[0] * g[2].dot(&n),
            f[1] * g[3].dot(&n),
            f[2] * g[4].dot(&n),
        ) - k0;
        (t, k)
    }

    /// Energy density `W(g)` (per unit reference area), its gradient and,
    /// optionally, its Hessian with respect to `g = (r_x, r_y, r_xx, r_yy, r_xy)`.
    #[inline(always)]
    fn density(
        &self,
        g: &[Vector3<f64>; 5],
        t0: &Vector3<f64>,
        k0: &Vector3<f64>,
        hess: Option<&mut Hess15>,
    ) -> (f64, [Vector3<f64>; 5]) {
        if self.curvature == Curvature::StretchNormalized {
            return self.density_stretch_normalized(g, t0, k0, hess);
        }
        let (rx, ry) = (g[0], g[1]);
        let c = rx.cross(&ry);
        let cn = c.norm();
        let n = c / cn;
        let t = Vector3::new(0.5 * rx.dot(&rx), 0.5 * ry.dot(&ry), 0.5 * rx.dot(&ry)) - t0;
        let k = Vector3::new(g[2].dot(&n), g[3].dot(&n), g[4].dot(&n)) - k0;
        let sm = self.d_mem * t;
        let sb = self.d_bend * k;
        let w = 0.5 * (t.dot(&sm) + k.dot(&sb));

        // All bending dependence on (r_x, r_y) is through v·n̂ with
        // v = Σ σb_ab r_ab held fixed; ∂(v·n̂)/∂c = (I − n̂n̂ᵀ) v / |c|.
        let v = g[2] * sb[0] + g[3] * sb[1] + g[4] * sb[2];
        let proj = Matrix3::identity() - n * n.transpose();
        let wc = proj * v / cn;
        // c = r_x × r_y: ∂c/∂r_x = −[r_y]×, ∂c/∂r_y = [r_x]×.
        let grad = [
            rx * sm[0] + ry * (0.5 * sm[2]) + ry.cross(&wc),
            ry * sm[1] + rx * (0.5 * sm[2]) + wc.cross(&rx),
            n * sb[0],
            n * sb[1],
            n * sb[2],
        ];

        if let Some(hm) = hess {
            for row in hm.iter_mut() {
                for blk in row.iter_mut() {
                    *blk = Matrix3::zeros();
                }
            }
            self.membrane_hessian(hm, &rx, &ry, &sm);

            // Bending: Gkᵀ D_b Gk + Σ σb_i ∂²k_i, with Gk's rows gk[i] = (∂n̂ᵀ/∂r_x r_{2+i},
            // ∂n̂ᵀ/∂r_y r_{2+i}, n̂ in slot 2+i, zeros): with dg[j][p] = Σ_i D_ij gk[i][p]
            // (p = 0, 1) the blocks are Σ_i gk[i][p] dg[i][q]ᵀ (p, q < 2), dg[j][p] n̂ᵀ
            // (q = 2 + j), n̂ dg[i][q]ᵀ (p = 2 + i) and D_ij n̂n̂ᵀ.
            let jcx = -skew(&ry);
            let jcy = skew(&rx);
            let nx = proj * jcx / cn; // ∂n̂/∂r_x
            let ny = proj * jcy / cn; // ∂n̂/∂r_y
            Self::bending_material(&self.d_bend, g, &n, &nx, &ny, hm);
            Self::normal_hessian(hm, &n, &v, &wc, cn, &rx, &ry, &sb);
        }
        (w, grad)
    }

    /// Membrane part of the density's Hessian, `Gtᵀ D_m Gt + Σ σm_i ∂²t_i`, added to the
    /// (zeroed) `hm`.
    #[inline(always)]
    fn membrane_hessian(
        &self,
        hm: &mut Hess15,
        rx: &Vector3<f64>,
        ry: &Vector3<f64>,
        sm: &Vector3<f64>,
    ) {
        let id = Matrix3::identity();
        Self::membrane_material(&self.d_mem, rx, ry, hm);
        hm[0][0] += id * sm[0];
        hm[1][1] += id * sm[1];
        hm[0][1] += id * (0.5 * sm[2]);
        hm[1][0] += id * (0.5 * sm[2]);
    }

    /// `Σ_i s_i ∂²(r_{2+i}·n̂)` added to `hm`, with `v = Σ s_i r_{2+i}`, `wc = (I − n̂n̂ᵀ) v/|c|`:
    /// the cross blocks `∂n̂/∂r_p s_i` and the second derivatives of `v·n̂(r_x × r_y)` with `v`
    /// fixed (chain rule through `c` plus the bilinear term of the cross product).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn normal_hessian(
        hm: &mut Hess15,
        n: &Vector3<f64>,
        v: &Vector3<f64>,
        wc: &Vector3<f64>,
        cn: f64,
        rx: &Vector3<f64>,
        ry: &Vector3<f64>,
        s: &Vector3<f64>,
    ) {
        let id = Matrix3::identity();
        let proj = id - n * n.transpose();
        let jcx = -skew(ry);
        let jcy = skew(rx);
        let nx = proj * jcx / cn; // ∂n̂/∂r_x
        let ny = proj * jcy / cn; // ∂n̂/∂r_y
        let (nxt, nyt) = (nx.transpose(), ny.transpose());
        for i in 0..3 {
            hm[2 + i][0] += nx * s[i];
            hm[0][2 + i] += nxt * s[i];
            hm[2 + i][1] += ny * s[i];
            hm[1][2 + i] += nyt * s[i];
        }
        let vn = v.dot(n);
        let hc = (n * n.transpose() * (3.0 * vn) - id * vn - v * n.transpose() - n * v.transpose())
            / (cn * cn);
        let sw = skew(wc);
        hm[0][0] += jcx.transpose() * hc * jcx;
        hm[0][1] += jcx.transpose() * hc * jcy - sw;
        hm[1][0] += jcy.transpose() * hc * jcx + sw;
        hm[1][1] += jcy.transpose() * hc * jcy;
    }

    /// [`Self::density`] for [`Curvature::StretchNormalized`]: `k_i = f_i u_i − k0_i` with
    /// `u = [r_xx·n̂, r_yy·n̂, r_xy·n̂]` and `f = [1/l_x, 1/l_y, (l_x l_y)^(−1/2)]`,
    /// `l_x = |r_x|`, `l_y = |r_y|`. With `σ = D_b k` and `s_i = σ_i f_i`, the terms through
    /// `u` are those of the paper's measure with `σ → s`; the terms through `f` come on top:
    /// `∂f_i/∂r_x = a_i ê_x`, `∂f_i/∂r_y = b_i ê_y`.
    #[inline(always)]
    fn density_stretch_normalized(
        &self,
        g: &[Vector3<f64>; 5],
        t0: &Vector3<f64>,
        k0: &Vector3<f64>,
        hess: Option<&mut Hess15>,
    ) -> (f64, [Vector3<f64>; 5]) {
        let (rx, ry) = (g[0], g[1]);
        let c = rx.cross(&ry);
        let cn = c.norm();
        let n = c / cn;
        let (lx, ly) = (rx.norm(), ry.norm());
        let (ex, ey) = (rx / lx, ry / ly);
        let f = stretch_factors(lx, ly);
        let u = [g[2].dot(&n), g[3].dot(&n), g[4].dot(&n)];
        let t = Vector3::new(0.5 * rx.dot(&rx), 0.5 * ry.dot(&ry), 0.5 * rx.dot(&ry)) - t0;
        let k = Vector3::new(f[0] * u[0], f[1] * u[1], f[2] * u[2]) - k0;
        let sm = self.d_mem * t;
        let sb = self.d_bend * k;
        let w = 0.5 * (t.dot(&sm) + k.dot(&sb));
        let s = [sb[0] * f[0], sb[1] * f[1], sb[2] * f[2]];
        let a = [-1.0 / (lx * lx), 0.0, -0.5 * f[2] / lx];
        let b = [0.0, -1.0 / (ly * ly), -0.5 * f[2] / ly];
        let su = [sb[0] * u[0], sb[1] * u[1], sb[2] * u[2]];
        let cx = su[0] * a[0] + su[2] * a[2];
        let cy = su[1] * b[1] + su[2] * b[2];

        let v = g[2] * s[0] + g[3] * s[1] + g[4] * s[2];
        let proj = Matrix3::identity() - n * n.transpose();
        let wc = proj * v / cn;
        let grad = [
            rx * sm[0] + ry * (0.5 * sm[2]) + ry.cross(&wc) + ex * cx,
            ry * sm[1] + rx * (0.5 * sm[2]) + wc.cross(&rx) + ey * cy,
            n * s[0],
            n * s[1],
            n * s[2],
        ];

        if let Some(hm) = hess {
            for row in hm.iter_mut() {
                for blk in row.iter_mut() {
                    *blk = Matrix3::zeros();
                }
            }
            self.membrane_hessian(hm, &rx, &ry, &sm);
            let jcx = -skew(&ry);
            let jcy = skew(&rx);
            let nx = proj * jcx / cn; // ∂n̂/∂r_x
            let ny = proj * jcy / cn; // ∂n̂/∂r_y
            let (nxt, nyt) = (nx.transpose(), ny.transpose());
            // ∂u_i/∂r_p and ∂f_i/∂r_p (p = x, y); ∂k_i/∂r_p = f_i ∂u_i + u_i ∂f_i,
            // ∂k_i/∂r_{2+i} = f_i n̂.
            let mut du = [[Vector3::zeros(); 2]; 3];
            let mut df = [[Vector3::zeros(); 2]; 3];
            let mut gk = [[Vector3::zeros(); 2]; 3];
            for i in 0..3 {
                du[i] = [nxt * g[2 + i], nyt * g[2 + i]];
                df[i] = [ex * a[i], ey * b[i]];
                for p in 0..2 {
                    gk[i][p] = du[i][p] * f[i] + df[i][p] * u[i];
                }
            }
            // Σ_ij D_ij ∂k_i ∂k_jᵀ.
            Self::bending_blocks(&self.d_bend, &gk, &n, &f, hm);
            // Σ_i s_i ∂²u_i (the paper's terms with σ → s).
            Self::normal_hessian(hm, &n, &v, &wc, cn, &rx, &ry, &Vector3::from(s));
            // Σ_i σ_i (∂f_i ∂u_iᵀ + ∂u_i ∂f_iᵀ).
            for i in 0..3 {
                for p in 0..2 {
                    for q in 0..2 {
                        hm[p][q] += (df[i][p] * du[i][q].transpose()
                            + du[i][p] * df[i][q].transpose())
                            * sb[i];
                    }
                    let blk = df[i][p] * n.transpose() * sb[i];
                    hm[p][2 + i] += blk;
                    hm[2 + i][p] += blk.transpose();
                }
            }
            // Σ_i σ_i u_i ∂²f_i.
            let id = Matrix3::identity();
            let (exx, eyy) = (ex * ex.transpose(), ey * ey.transpose());
            let dax = su[0] * (2.0 / (lx * lx * lx)) + su[2] * (0.75 * f[2] / (lx * lx));
            let day = su[1] * (2.0 / (ly * ly * ly)) + su[2] * (0.75 * f[2] / (ly * ly));
            hm[0][0] += exx * dax + (id - exx) * (cx / lx);
            hm[1][1] += eyy * day + (id - eyy) * (cy / ly);
            let cross = ex * ey.transpose() * (su[2] * f[2] / (4.0 * lx * ly));
            hm[0][1] += cross;
            hm[1][0] += cross.transpose();
        }
        (w, grad)
    }

    #[inline(always)]
    fn gather_g(e: &Vec36, d: &[Shape12; 5]) -> [Vector3<f64>; 5] {
        [
            gather(e, &d[0]),
            gather(e, &d[1]),
            gather(e, &d[2]),
            gather(e, &d[3]),
            gather(e, &d[4]),
        ]
    }

    /// Strain energy `U(e)` (J).
    pub fn strain_energy(&self, e: &Vec36) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if simd::avx2_fma() {
            // SAFETY: the CPU has the features the function is compiled for (checked above).
            return unsafe { self.strain_energy_avx2(e) };
        }
        self.strain_energy_body(e)
    }

    /// [`Self::strain_energy`] compiled for AVX2 and FMA (the same operations in the same
    /// order: bit-identical).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn strain_energy_avx2(&self, e: &Vec36) -> f64 {
        self.strain_energy_body(e)
    }

    #[inline(always)]
    fn strain_energy_body(&self, e: &Vec36) -> f64 {
        let mut unused = Vec36::zeros();
        lanes::energy_and_force::<false>(
            &self.lanes,
            self.curvature,
            &self.d_mem,
            &self.d_bend,
            e,
            &mut unused,
        )
    }

    /// Elastic force `Q_s = ∂U/∂e` (generalised forces, N for position DOFs),
    /// written into `out` (overwritten). Allocation-free.
    pub fn elastic_force_into(&self, e: &Vec36, out: &mut Vec36) {
        self.energy_and_force_into(e, out);
    }

    /// Strain energy and elastic force in one pass (the kinematics shared): returns `U(e)`,
    /// writes `Q_s` into `out` (overwritten). Allocation-free; what a line search on the
    /// potential needs at each trial point.
    pub fn energy_and_force_into(&self, e: &Vec36, out: &mut Vec36) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if simd::avx2_fma() {
            // SAFETY: the CPU has the features the function is compiled for (checked above).
            return unsafe { self.energy_and_force_avx2(e, out) };
        }
        self.energy_and_force_body(e, out)
    }

    /// [`Self::energy_and_force_into`] compiled for AVX2 and FMA (same operations, in the same
    /// order: the results are bit-identical; the compiler only uses wider registers).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn energy_and_force_avx2(&self, e: &Vec36, out: &mut Vec36) -> f64 {
        self.energy_and_force_body(e, out)
    }

    #[inline(always)]
    fn energy_and_force_body(&self, e: &Vec36, out: &mut Vec36) -> f64 {
        lanes::energy_and_force::<true>(
            &self.lanes,
            self.curvature,
            &self.d_mem,
            &self.d_bend,
            e,
            out,
        )
    }

    /// Energy and force one Gauss point at a time with the scalar density (the tangent's):
    /// the reference of the lane kernel's test.
    #[cfg(test)]
    fn energy_and_force_scalar(&self, e: &Vec36, out: &mut Vec36) -> f64 {
        out.fill(0.0);
        let mut energy = 0.0;
        for gp in &self.gauss {
            let g = Self::gather_g(e, &gp.d);
            let (w, grad) = self.density(&g, &gp.t0, &gp.k0, None);
            energy += gp.weight * w;
            add_gauss_force(out, &grad, &gp.d, gp.weight);
        }
        energy
    }

    /// Tangent stiffness `K = ∂Q_s/∂e` (exact, symmetric), written into `out`
    /// (overwritten). Allocation-free.
    pub fn tangent_into(&self, e: &Vec36, out: &mut Mat36) {
        let mut q = Vec36::zeros();
        self.force_and_tangent_into(e, &mut q, out);
    }

    /// Elastic force and tangent in one pass (shares the kinematics).
    pub fn force_and_tangent_into(&self, e: &Vec36, force: &mut Vec36, tangent: &mut Mat36) {
        force.fill(0.0);
        tangent.fill(0.0);
        let mut hm: Hess15 = [[Matrix3::zeros(); 5]; 5];
        for gp in &self.gauss {
            let g = Self::gather_g(e, &gp.d);
            let (_, grad) = self.density(&g, &gp.t0, &gp.k0, Some(&mut hm));
            let w = gp.weight;
            add_gauss_force(force, &grad, &gp.d, w);
            // K_kl = Σ_pq s_p[k] H_pq s_q[l]; contract p first (12×5 blocks).
            let mut left = [[Matrix3::zeros(); 5]; 12];
            for k in 0..12 {
                for q in 0..5 {
                    let mut blk = Matrix3::zeros();
                    for p in 0..5 {
                        blk += hm[p][q] * gp.d[p][k];
                    }
                    left[k][q] = blk * w;
                }
            }
            // The tangent is symmetric (K_lk = K_klᵀ): the upper blocks here, mirrored below.
            for k in 0..12 {
                for l in k..12 {
                    let mut blk = Matrix3::zeros();
                    for q in 0..5 {
                        blk += left[k][q] * gp.d[q][l];
                    }
                    let mut dst = tangent.fixed_view_mut::<3, 3>(3 * k, 3 * l);
                    dst += blk;
                }
            }
        }
        for k in 0..12 {
            for l in 0..k {
                let blk = tangent.fixed_view::<3, 3>(3 * l, 3 * k).transpose();
                tangent.fixed_view_mut::<3, 3>(3 * k, 3 * l).copy_from(&blk);
            }
        }
    }

    /// Elastic force and tangent in one pass, the tangent as one matrix product.
    ///
    /// `K_{(k,α),(l,β)} = Σ_g w_g Σ_pq s_p[k] H_pq[α,β] s_q[l]`: for each of the six component
    /// pairs (α ≤ β) the 12×12 block is `Σ_g (w_g H^{αβ}_g S_g)ᵀ S_g`, so all six are one product
    /// of the stacked `(w H^{αβ} S)ᵀ` (72 × 5n_g) with the stacked derivative rows `S`
    /// (5n_g × 12, fixed), which runs at the speed of a tuned matrix kernel instead of 3×3
    /// block updates. The same numbers as [`Self::force_and_tangent_into`] to rounding;
    /// `scratch` holds the factors (no allocation once sized).
    pub fn force_and_tangent_with(
        &self,
        e: &Vec36,
        force: &mut Vec36,
        tangent: &mut Mat36,
        scratch: &mut PlateScratch,
    ) {
        #[cfg(target_arch = "x86_64")]
        if simd::avx2_fma() {
            // SAFETY: the CPU has the features the function is compiled for (checked above).
            return unsafe { self.force_and_tangent_avx2(e, force, tangent, scratch) };
        }
        self.force_and_tangent_body(e, force, tangent, scratch)
    }

    /// [`Self::force_and_tangent_with`] compiled for AVX2 and FMA (bit-identical results, see
    /// [`Self::energy_and_force_avx2`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn force_and_tangent_avx2(
        &self,
        e: &Vec36,
        force: &mut Vec36,
        tangent: &mut Mat36,
        scratch: &mut PlateScratch,
    ) {
        self.force_and_tangent_body(e, force, tangent, scratch)
    }

    #[inline(always)]
    fn force_and_tangent_body(
        &self,
        e: &Vec36,
        force: &mut Vec36,
        tangent: &mut Mat36,
        scratch: &mut PlateScratch,
    ) {
        self.tangent_body::<false>(e, force, tangent, scratch)
    }

    /// The tangent (`MATERIAL` false: with the elastic force) or its material part
    /// ([`Self::material_tangent_into`]; `force` untouched).
    #[inline(always)]
    fn tangent_body<const MATERIAL: bool>(
        &self,
        e: &Vec36,
        force: &mut Vec36,
        tangent: &mut Mat36,
        scratch: &mut PlateScratch,
    ) {
        const PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
        let nr = 5 * self.gauss.len();
        scratch.t.resize(nr * 72, 0.0);
        scratch.k.resize(72 * 12, 0.0);
        if !MATERIAL {
            force.fill(0.0);
        }
        let mut hm: Hess15 = [[Matrix3::zeros(); 5]; 5];
        for (gi, gp) in self.gauss.iter().enumerate() {
            let g = Self::gather_g(e, &gp.d);
            let w = gp.weight;
            if MATERIAL {
                Self::material_hessian(&self.d_mem, &self.d_bend, &g, &mut hm);
            } else {
                let (_, grad) = self.density(&g, &gp.t0, &gp.k0, Some(&mut hm));
                add_gauss_force(force, &grad, &gp.d, w);
            }
            for p in 0..5 {
                // Column 5g + p of the left factor: for each pair, row p of w·H^{ab}·S.
                let col = &mut scratch.t[72 * (5 * gi + p)..72 * (5 * gi + p + 1)];
                for (pi, &(a, b)) in PAIRS.iter().enumerate() {
                    let mut row = gp.d[0] * (w * hm[p][0][(a, b)]);
                    for q in 1..5 {
                        row.axpy(w * hm[p][q][(a, b)], &gp.d[q], 1.0);
                    }
                    col[12 * pi..12 * pi + 12].copy_from_slice(row.as_slice());
                }
            }
        }
        let lhs = faer::MatRef::from_column_major_slice(&scratch.t, 72, nr);
        let rhs = faer::MatRef::from_column_major_slice(&self.s_rows, nr, 12);
        let dst = faer::MatMut::from_column_major_slice_mut(&mut scratch.k, 72, 12);
        faer::linalg::matmul::matmul(dst, faer::Accum::Replace, lhs, rhs, 1.0, faer::Par::Seq);
        // scratch.k[(12 pi + l) + 72 k] = K^{ab}_{kl}.
        let kk = &scratch.k;
        let out = tangent.as_mut_slice();
        for (pi, &(a, b)) in PAIRS.iter().enumerate() {
            for k in 0..12 {
                let col = &kk[72 * k + 12 * pi..72 * k + 12 * pi + 12];
                // A symmetric block (a = b): its upper half, mirrored, so K is exactly symmetric.
                let l0 = if a == b { k } else { 0 };
                for l in l0..12 {
                    let v = col[l];
                    let (i, j) = (3 * k + a, 3 * l + b);
                    out[i + 36 * j] = v;
                    out[j + 36 * i] = v;
                }
            }
        }
    }

    /// The material part of the tangent, `K_m = ∫ Jᵀ D J dA0` with `J = ∂(ε, κ)/∂e` the
    /// Jacobian of the membrane strains and curvatures ([`Curvature::SecondFundamentalForm`]):
    /// the tangent without its stress terms. Positive semi-definite at any state, and zero on
    /// rigid velocities at that state (their strain rates vanish), so `β K_m(q) v` is the
    /// objective (Kelvin–Voigt) damping force of strain rates, where `β K(q0) v` resists rigid
    /// rotations away from `q0`. With [`Curvature::StretchNormalized`] the curvature's Jacobian
    /// is not this one: `None`.
    pub fn material_tangent_into(
        &self,
        e: &Vec36,
        out: &mut Mat36,
        scratch: &mut PlateScratch,
    ) -> Option<()> {
        if self.curvature != Curvature::SecondFundamentalForm {
            return None;
        }
        let mut unused = Vec36::zeros();
        self.tangent_body::<true>(e, &mut unused, out, scratch);
        Some(())
    }

    /// The strain-rate force `K_m(e) ė = ∫ Jᵀ D (J ė) dA0` at coordinates `e` and velocities
    /// `ė` ([`Self::material_tangent_into`] times `ė`, without forming it), written into `out`;
    /// `None` as there.
    pub fn material_force_into(&self, e: &Vec36, ed: &Vec36, out: &mut Vec36) -> Option<()> {
        if self.curvature != Curvature::SecondFundamentalForm {
            return None;
        }
        out.fill(0.0);
        let mut hm: Hess15 = [[Matrix3::zeros(); 5]; 5];
        for gp in &self.gauss {
            let g = Self::gather_g(e, &gp.d);
            let gd = Self::gather_g(ed, &gp.d);
            Self::material_hessian(&self.d_mem, &self.d_bend, &g, &mut hm);
            let mut f = [Vector3::zeros(); 5];
            for (p, fp) in f.iter_mut().enumerate() {
                for (q, gq) in gd.iter().enumerate() {
                    *fp += hm[p][q] * gq;
                }
            }
            add_gauss_force(out, &f, &gp.d, gp.weight);
        }
        Some(())
    }

    /// `Jᵀ D J` of the density at `g` (the Hessian of [`Self::density`] without the stress
    /// terms): membrane `Gtᵀ D_m Gt` and bending `Gkᵀ D_b Gk`, `Gk`'s rows
    /// `(∂n̂ᵀ/∂r_x r_{2+i}, ∂n̂ᵀ/∂r_y r_{2+i}, n̂ in slot 2+i)`.
    #[inline(always)]
    fn material_hessian(
        d_mem: &Matrix3<f64>,
        d_bend: &Matrix3<f64>,
        g: &[Vector3<f64>; 5],
        hm: &mut Hess15,
    ) {
        for row in hm.iter_mut() {
            for blk in row.iter_mut() {
                *blk = Matrix3::zeros();
            }
        }
        let (rx, ry) = (g[0], g[1]);
        Self::membrane_material(d_mem, &rx, &ry, hm);
        let c = rx.cross(&ry);
        let cn = c.norm();
        let n = c / cn;
        let proj = Matrix3::identity() - n * n.transpose();
        let nx = proj * (-skew(&ry)) / cn;
        let ny = proj * skew(&rx) / cn;
        Self::bending_material(d_bend, g, &n, &nx, &ny, hm);
    }

    /// `Gtᵀ D_m Gt` (the membrane strains' Jacobian `Gt` on `(r_x, r_y)`) added to `hm`.
    #[inline(always)]
    fn membrane_material(
        d_mem: &Matrix3<f64>,
        rx: &Vector3<f64>,
        ry: &Vector3<f64>,
        hm: &mut Hess15,
    ) {
        let z = Vector3::zeros();
        let gt = [[*rx, z], [z, *ry], [ry * 0.5, rx * 0.5]];
        for p in 0..2 {
            for q in 0..2 {
                let mut blk = Matrix3::zeros();
                for i in 0..3 {
                    let mut u = Vector3::zeros();
                    for j in 0..3 {
                        u += gt[j][q] * d_mem[(i, j)];
                    }
                    blk += gt[i][p] * u.transpose();
                }
                hm[p][q] += blk;
            }
        }
    }

    /// `Gkᵀ D_b Gk` added to `hm`: `Gk`'s rows `gk[i] = (∂n̂ᵀ/∂r_x r_{2+i}, ∂n̂ᵀ/∂r_y r_{2+i},
    /// n̂ in slot 2+i, zeros)`; with `dg[j][p] = Σ_i D_ij gk[i][p]` (p = 0, 1) the blocks are
    /// `Σ_i gk[i][p] dg[i][q]ᵀ` (p, q < 2), `dg[j][p] n̂ᵀ` (q = 2 + j), `n̂ dg[i][q]ᵀ`
    /// (p = 2 + i) and `D_ij n̂n̂ᵀ`. `nx`, `ny` are `∂n̂/∂r_x`, `∂n̂/∂r_y`.
    #[inline(always)]
    fn bending_material(
        db: &Matrix3<f64>,
        g: &[Vector3<f64>; 5],
        n: &Vector3<f64>,
        nx: &Matrix3<f64>,
        ny: &Matrix3<f64>,
        hm: &mut Hess15,
    ) {
        let (nxt, nyt) = (nx.transpose(), ny.transpose());
        let mut gk = [[Vector3::zeros(); 2]; 3];
        for i in 0..3 {
            gk[i][0] = nxt * g[2 + i];
            gk[i][1] = nyt * g[2 + i];
        }
        Self::bending_blocks(db, &gk, n, &[1.0; 3], hm);
    }

    /// `Σ_ij D_ij ∂k_i ∂k_jᵀ` added to `hm`, for curvatures with `∂k_i/∂r_p = gk[i][p]`
    /// (p = x, y) and `∂k_i/∂r_{2+i} = f_i n̂`: with `dg[j][p] = Σ_i D_ij gk[i][p]` the blocks
    /// are `Σ_i gk[i][p] dg[i][q]ᵀ` (p, q < 2), `dg[j][p] (f_j n̂)ᵀ` (q = 2 + j) and
    /// `D_ij f_i f_j n̂n̂ᵀ` (both measures of [`Curvature`]; `f = 1` for the paper's).
    #[inline(always)]
    fn bending_blocks(
        db: &Matrix3<f64>,
        gk: &[[Vector3<f64>; 2]; 3],
        n: &Vector3<f64>,
        f: &[f64; 3],
        hm: &mut Hess15,
    ) {
        let mut dg = [[Vector3::zeros(); 2]; 3];
        for j in 0..3 {
            for p in 0..2 {
                dg[j][p] = gk[0][p] * db[(j, 0)] + gk[1][p] * db[(j, 1)] + gk[2][p] * db[(j, 2)];
            }
        }
        for p in 0..2 {
            for q in 0..2 {
                hm[p][q] += gk[0][p] * dg[0][q].transpose()
                    + gk[1][p] * dg[1][q].transpose()
                    + gk[2][p] * dg[2][q].transpose();
            }
            for j in 0..3 {
                let blk = dg[j][p] * (n * f[j]).transpose();
                hm[p][2 + j] += blk;
                hm[2 + j][p] += blk.transpose();
            }
        }
        let nn = n * n.transpose();
        for i in 0..3 {
            for j in 0..3 {
                hm[2 + i][2 + j] += nn * (db[(i, j)] * f[i] * f[j]);
            }
        }
    }

    /// Consistent mass matrix `M = ρ h ∫ Sᵀ S dA0` (kg), constant.
    pub fn mass_matrix_into(&self, out: &mut Mat36) {
        out.fill(0.0);
        for k in 0..12 {
            for l in 0..12 {
                let m = self.mass12[(k, l)];
                for i in 0..3 {
                    out[(3 * k + i, 3 * l + i)] = m;
                }
            }
        }
    }

    /// Consistent mass matrix by value (see [`Self::mass_matrix_into`]).
    pub fn mass_matrix(&self) -> Mat36 {
        let mut m = Mat36::zeros();
        self.mass_matrix_into(&mut m);
        m
    }

    /// Consistent generalised force `∫ Sᵀ f dA0` of a fixed-direction
    /// traction `f` (N/m² of reference area).
    pub fn surface_load(&self, traction: Vector3<f64>) -> Vec36 {
        let mut out = Vec36::zeros();
        for (w, n) in &self.load_points {
            for k in 0..12 {
                let mut dst = out.fixed_rows_mut::<3>(3 * k);
                dst += traction * (w * n[k]);
            }
        }
        out
    }

    /// Consistent generalised force `∫ Sᵀ f ds` of a fixed-direction line
    /// load `f` (N/m of reference length) on an edge:
    /// 0: η = 0 (nodes 1–2), 1: ξ = 1 (2–3), 2: η = 1 (3–4), 3: ξ = 0 (4–1).
    ///
    /// # Panics
    /// If `edge > 3`.
    pub fn edge_load(&self, edge: usize, force_per_length: Vector3<f64>) -> Vec36 {
        let (xs, ws) = &self.edge_rule;
        let len = match edge {
            0 | 2 => self.a,
            1 | 3 => self.b,
            _ => panic!("edge index must be 0..4, got {edge}"),
        };
        let mut out = Vec36::zeros();
        for (&t, &w) in xs.iter().zip(ws) {
            let (xi, eta) = match edge {
                0 => (t, 0.0),
                1 => (1.0, t),
                2 => (t, 1.0),
                _ => (0.0, t),
            };
            let n = self.shape.values(xi, eta);
            for k in 0..12 {
                let mut dst = out.fixed_rows_mut::<3>(3 * k);
                dst += force_per_length * (w * len * n[k]);
            }
        }
        out
    }

    /// Position `r(ξ, η)`.
    pub fn position(&self, e: &Vec36, xi: f64, eta: f64) -> Vector3<f64> {
        gather(e, &self.shape.values(xi, eta))
    }

    /// Membrane strain `ε = [E11, E22, 2E12]` and curvature change
    /// `κ = [b11, b22, 2b12]` (1/m) in the orthonormal material frame.
    pub fn membrane_strain_and_curvature(
        &self,
        e: &Vec36,
        xi: f64,
        eta: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let sd = self.shape.eval(xi, eta);
        let d = [sd.x, sd.y, sd.xx, sd.yy, sd.xy];
        let z = Vector3::zeros();
        let (t0, k0) = Self::covariant_raw(self.curvature, &self.e0, &d, &z, &z);
        let (t, k) = Self::covariant_raw(self.curvature, e, &d, &t0, &k0);
        (self.to_voigt * t, self.to_voigt * k)
    }

    /// Plane-stress von Mises stress of `σ = [σ11, σ22, σ12]`.
    fn von_mises_of(s: Vector3<f64>) -> f64 {
        (s[0] * s[0] - s[0] * s[1] + s[1] * s[1] + 3.0 * s[2] * s[2]).sqrt()
    }

    /// Von Mises stress of `σ = D(ε + zκ)` maximised over `z = ±h/2`.
    fn von_mises_from(&self, eps: &Vector3<f64>, kap: &Vector3<f64>) -> f64 {
        let hh = 0.5 * self.material.thickness;
        let top = Self::von_mises_of(self.d_plane * (eps + kap * hh));
        let bot = Self::von_mises_of(self.d_plane * (eps - kap * hh));
        top.max(bot)
    }

    /// At `(ξ, η)`: the membrane strain `[E11, E22, 2E12]` (material frame), the von Mises
    /// stress of the mid-surface (`z = 0`) and the larger of the two faces `z = ±h/2` (Pa).
    pub fn strain_and_von_mises_at(
        &self,
        e: &Vec36,
        xi: f64,
        eta: f64,
    ) -> (Vector3<f64>, f64, f64) {
        let (eps, kap) = self.membrane_strain_and_curvature(e, xi, eta);
        (
            eps,
            Self::von_mises_of(self.d_plane * eps),
            self.von_mises_from(&eps, &kap),
        )
    }

    /// Plane-stress von Mises stress (Pa) at `(ξ, η)`, the larger of the two
    /// surfaces `z = ±h/2`.
    pub fn von_mises_at(&self, e: &Vec36, xi: f64, eta: f64) -> f64 {
        let (eps, kap) = self.membrane_strain_and_curvature(e, xi, eta);
        self.von_mises_from(&eps, &kap)
    }

    /// Largest von Mises stress over the stiffness Gauss points and where it occurs.
    pub fn von_mises_gauss_max(&self, e: &Vec36) -> (f64, (f64, f64)) {
        let mut best = (f64::NEG_INFINITY, (0.0, 0.0));
        for gp in &self.gauss {
            let (t, k) = Self::covariant_raw(self.curvature, e, &gp.d, &gp.t0, &gp.k0);
            let vm = self.von_mises_from(&(self.to_voigt * t), &(self.to_voigt * k));
            if vm.is_nan() {
                // A degenerate configuration: the stress is undefined, and says so.
                return (f64::NAN, (gp.xi, gp.eta));
            }
            if vm > best.0 {
                best = (vm, (gp.xi, gp.eta));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Rotation3, Unit};
    use std::f64::consts::PI;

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
        fn unit(&mut self) -> Vector3<f64> {
            loop {
                let v = Vector3::new(
                    self.range(-1.0, 1.0),
                    self.range(-1.0, 1.0),
                    self.range(-1.0, 1.0),
                );
                let n = v.norm();
                if n > 0.1 && n < 1.0 {
                    return v / n;
                }
            }
        }
        fn rotation(&mut self) -> Rotation3<f64> {
            let axis = Unit::new_normalize(self.unit());
            Rotation3::from_axis_angle(&axis, self.range(0.3, 3.0))
        }
    }

    /// Rotated flat parallelogram with edges a·Â, b·B̂ at angle α.
    fn make_plate(
        a: f64,
        b: f64,
        alpha_deg: f64,
        rot: &Rotation3<f64>,
        origin: Vector3<f64>,
        mat: PlateMaterial,
    ) -> ThinPlate {
        let al = alpha_deg.to_radians();
        let ea = rot * Vector3::new(a, 0.0, 0.0);
        let eb = rot * Vector3::new(b * al.cos(), b * al.sin(), 0.0);
        let (a1, b1, al1, e0) = flat_reference(origin, ea, eb);
        assert!((a1 - a).abs() < 1e-12 && (b1 - b).abs() < 1e-12 && (al1 - al).abs() < 1e-12);
        ThinPlate::new(a1, b1, al1, &e0, mat, Quadrature::default())
    }

    fn perturbed(rng: &mut XorShift, e0: &Vec36, size: f64) -> Vec36 {
        // Position DOFs perturbed by 0.05–0.2 of the element size, gradients by 0.05–0.2.
        let mut e = *e0;
        for i in 0..36 {
            let is_pos = (i % 9) < 3;
            let amp = rng.range(0.05, 0.2) * if is_pos { size } else { 1.0 };
            e[i] += amp * if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
        }
        e
    }

    const ANGLES: [f64; 4] = [90.0, 76.0, 104.0, 60.0];

    fn materials() -> [PlateMaterial; 2] {
        // Default thin film (membrane dominated) and a thick one so that the
        // bending terms carry a visible share of force and tangent.
        [
            PlateMaterial::default(),
            PlateMaterial {
                thickness: 0.3,
                ..PlateMaterial::default()
            },
        ]
    }

    const CURVATURES: [Curvature; 2] = [
        Curvature::SecondFundamentalForm,
        Curvature::StretchNormalized,
    ];

    /// Every material with every bending measure.
    fn material_curvatures() -> Vec<(PlateMaterial, Curvature)> {
        materials()
            .into_iter()
            .flat_map(|m| CURVATURES.map(|c| (m, c)))
            .collect()
    }

    #[test]
    fn force_is_gradient_of_energy() {
        let mut rng = XorShift(0xDEADBEEF);
        for (mat, curv) in material_curvatures() {
            for &al in &ANGLES {
                let rot = rng.rotation();
                let p = make_plate(1.2, 0.8, al, &rot, Vector3::new(0.3, -0.2, 0.5), mat)
                    .with_curvature(curv);
                for _ in 0..2 {
                    let e = perturbed(&mut rng, p.reference(), 1.0);
                    let mut q = Vec36::zeros();
                    p.elastic_force_into(&e, &mut q);
                    let h = 1e-6;
                    let mut qfd = Vec36::zeros();
                    for i in 0..36 {
                        let (mut ep, mut em) = (e, e);
                        ep[i] += h;
                        em[i] -= h;
                        qfd[i] = (p.strain_energy(&ep) - p.strain_energy(&em)) / (2.0 * h);
                    }
                    let rel = (qfd - q).norm() / q.norm();
                    // The fused evaluation gives the same energy and force.
                    let mut q2 = Vec36::zeros();
                    let u = p.energy_and_force_into(&e, &mut q2);
                    assert!((u - p.strain_energy(&e)).abs() <= 1e-13 * u.abs());
                    assert!((q2 - q).norm() <= 1e-13 * q.norm());
                    println!(
                        "FD force  {curv:?} alpha={al:>5} h={:<6} rel err {rel:.2e}",
                        mat.thickness
                    );
                    assert!(rel < 1e-6, "alpha={al} h={} rel={rel:e}", mat.thickness);
                }
            }
        }
    }

    /// The energy and force over four Gauss points at a time ([`lanes`]) are those of the
    /// scalar density one point at a time, to rounding, for both bending measures and for
    /// quadrature orders whose last group is padded (1, 2, 3, 5 points per direction: 1, 4, 9,
    /// 25 points), and a degenerate state is NaN in both.
    #[test]
    fn lanes_of_four_gauss_points_equal_the_scalar_density() {
        let mut rng = XorShift(0xA11CE);
        for (mat, curv) in material_curvatures() {
            for order in [1, 2, 3, 5] {
                let al = ANGLES[order % 4].to_radians();
                let rot = rng.rotation();
                let ea = rot * Vector3::new(1.1, 0.0, 0.0);
                let eb = rot * Vector3::new(0.7 * al.cos(), 0.7 * al.sin(), 0.0);
                let (a, b, alpha, e0) = flat_reference(Vector3::new(0.2, 0.1, -0.4), ea, eb);
                let quad = Quadrature {
                    stiffness: order,
                    mass: 4,
                };
                let p = ThinPlate::new(a, b, alpha, &e0, mat, quad).with_curvature(curv);
                for _ in 0..3 {
                    let e = perturbed(&mut rng, p.reference(), 1.0);
                    let (mut f1, mut f2) = (Vec36::zeros(), Vec36::zeros());
                    let u1 = p.energy_and_force_scalar(&e, &mut f1);
                    let u2 = p.energy_and_force_into(&e, &mut f2);
                    let du = (u1 - u2).abs() / u1.abs();
                    let df = (f1 - f2).norm() / f1.norm();
                    assert!(
                        du < 1e-13 && df < 1e-13,
                        "{curv:?} order {order}: {du:e} {df:e}"
                    );
                }
                // The element collapsed to a point: no normal.
                let e = Vec36::zeros();
                let mut f = Vec36::zeros();
                assert!(p.energy_and_force_into(&e, &mut f).is_nan());
                assert!(p.energy_and_force_scalar(&e, &mut f).is_nan());
            }
        }
    }

    #[test]
    fn product_form_of_the_tangent_equals_the_block_form() {
        let mut rng = XorShift(0xC0FFEE);
        let mut scratch = PlateScratch::default();
        for (mat, curv) in material_curvatures() {
            for &al in &ANGLES {
                let rot = rng.rotation();
                let p = make_plate(1.2, 0.8, al, &rot, Vector3::new(0.3, -0.2, 0.5), mat)
                    .with_curvature(curv);
                for _ in 0..3 {
                    let e = perturbed(&mut rng, p.reference(), 1.0);
                    let (mut f1, mut k1) = (Vec36::zeros(), Mat36::zeros());
                    let (mut f2, mut k2) = (Vec36::zeros(), Mat36::zeros());
                    p.force_and_tangent_into(&e, &mut f1, &mut k1);
                    p.force_and_tangent_with(&e, &mut f2, &mut k2, &mut scratch);
                    assert_eq!(f1, f2);
                    let rel = (k1 - k2).norm() / k1.norm();
                    assert!(rel < 1e-13, "alpha={al}: {rel:e}");
                    assert_eq!(k2, k2.transpose(), "exactly symmetric");
                }
            }
        }
    }

    /// The AVX2 variants run the same operations in the same order as the portable code: the
    /// results are equal bit for bit, so a machine's CPU never changes a path.
    #[test]
    fn cpu_variants_of_the_kernels_are_bit_identical() {
        let mut rng = XorShift(0xFEED_BEEF);
        let mut scratch = PlateScratch::default();
        for mat in materials() {
            for &al in &ANGLES {
                let rot = rng.rotation();
                let p = make_plate(1.1, 0.7, al, &rot, Vector3::new(0.1, 0.4, -0.3), mat);
                let e = perturbed(&mut rng, p.reference(), 1.0);
                let (mut f1, mut k1) = (Vec36::zeros(), Mat36::zeros());
                let (mut f2, mut k2) = (Vec36::zeros(), Mat36::zeros());
                p.force_and_tangent_body(&e, &mut f1, &mut k1, &mut scratch);
                p.force_and_tangent_with(&e, &mut f2, &mut k2, &mut scratch);
                assert_eq!(f1, f2);
                assert_eq!(k1, k2);
                let (mut g1, mut g2) = (Vec36::zeros(), Vec36::zeros());
                let u1 = p.energy_and_force_body(&e, &mut g1);
                let u2 = p.energy_and_force_into(&e, &mut g2);
                assert_eq!(u1.to_bits(), u2.to_bits());
                assert_eq!(g1, g2);
                assert_eq!(
                    p.strain_energy_body(&e).to_bits(),
                    p.strain_energy(&e).to_bits()
                );
                // The energy pass alone sums as the energy-and-force pass does.
                assert_eq!(p.strain_energy(&e).to_bits(), u2.to_bits());
            }
        }
        #[cfg(target_arch = "x86_64")]
        println!("AVX2+FMA variant in use: {}", super::simd::avx2_fma());
    }

    /// The material tangent at a stressed state `e` is the tangent at `e` of the same plate
    /// whose stress-free reference is `e` (its stress terms vanish there); it is positive
    /// semi-definite and annihilates rigid velocities at `e` (objective damping).
    #[test]
    fn material_tangent_is_the_stress_free_tangent_and_objective() {
        let mut rng = XorShift(0x005E_ED0F_DA4B);
        for mat in materials() {
            for &al in &ANGLES {
                let rot = rng.rotation();
                let p = make_plate(0.9, 1.4, al, &rot, Vector3::new(-1.0, 2.0, 0.1), mat);
                let e = perturbed(&mut rng, p.reference(), 0.3);
                let mut km = Mat36::zeros();
                p.material_tangent_into(&e, &mut km, &mut PlateScratch::default())
                    .unwrap();
                let at_e = ThinPlate::new(p.a(), p.b(), p.alpha(), &e, mat, Quadrature::default());
                let mut k = Mat36::zeros();
                at_e.tangent_into(&e, &mut k);
                let rel = (km - k).norm() / k.norm();
                assert!(rel < 1e-12, "alpha {al}: {rel:e}");
                // The full tangent at e differs (the stress terms).
                let mut kf = Mat36::zeros();
                p.tangent_into(&e, &mut kf);
                assert!((kf - km).norm() > 1e-6 * kf.norm());
                let eig = km.symmetric_eigenvalues();
                assert!(eig.min() >= -1e-10 * eig.max(), "{}", eig.min());
                // Rigid velocities: every nodal vector turns (ω×) and positions also translate.
                let w = rng.unit();
                let u = rng.unit();
                let mut v = Vec36::zeros();
                for blk in 0..12 {
                    let r = Vector3::new(e[3 * blk], e[3 * blk + 1], e[3 * blk + 2]);
                    let mut d = w.cross(&r);
                    if blk % 3 == 0 {
                        d += u;
                    }
                    v.fixed_rows_mut::<3>(3 * blk).copy_from(&d);
                }
                let mut fv = Vec36::zeros();
                p.material_force_into(&e, &v, &mut fv).unwrap();
                let vr = perturbed(&mut rng, &Vec36::zeros(), 1.0);
                let mut fr = Vec36::zeros();
                p.material_force_into(&e, &vr, &mut fr).unwrap();
                assert!((fr - km * vr).norm() <= 1e-12 * (km * vr).norm());
                let r = (km * v).norm() / (km.norm() * v.norm());
                assert!(fv.norm() <= 1e-12 * km.norm() * v.norm());
                let rf = (kf * v).norm() / (kf.norm() * v.norm());
                println!("alpha {al}: |K_m v_rigid| {r:.1e}, |K v_rigid| {rf:.1e} (relative)");
                assert!(r < 1e-12, "{r:e}");
            }
        }
        let p = make_plate(
            1.0,
            1.0,
            90.0,
            &Rotation3::identity(),
            Vector3::zeros(),
            materials()[0],
        )
        .with_curvature(Curvature::StretchNormalized);
        assert!(p
            .material_tangent_into(
                p.reference(),
                &mut Mat36::zeros(),
                &mut PlateScratch::default()
            )
            .is_none());
    }

    #[test]
    fn tangent_is_jacobian_of_force() {
        let mut rng = XorShift(0x1234_5678_9ABC);
        for (mat, curv) in material_curvatures() {
            for &al in &ANGLES {
                let rot = rng.rotation();
                let p = make_plate(0.9, 1.4, al, &rot, Vector3::new(-1.0, 2.0, 0.1), mat)
                    .with_curvature(curv);
                for _ in 0..2 {
                    let e = perturbed(&mut rng, p.reference(), 1.0);
                    let (mut q, mut k) = (Vec36::zeros(), Mat36::zeros());
                    p.force_and_tangent_into(&e, &mut q, &mut k);
                    let mut q2 = Vec36::zeros();
                    p.elastic_force_into(&e, &mut q2);
                    assert!((q - q2).norm() <= 1e-12 * q.norm());
                    let h = 1e-6;
                    let mut kfd = Mat36::zeros();
                    let (mut qp, mut qm) = (Vec36::zeros(), Vec36::zeros());
                    for j in 0..36 {
                        let (mut ep, mut em) = (e, e);
                        ep[j] += h;
                        em[j] -= h;
                        p.elastic_force_into(&ep, &mut qp);
                        p.elastic_force_into(&em, &mut qm);
                        kfd.set_column(j, &((qp - qm) / (2.0 * h)));
                    }
                    let rel = (kfd - k).norm() / k.norm();
                    println!(
                        "FD tangent {curv:?} alpha={al:>5} h={:<6} rel err {rel:.2e}",
                        mat.thickness
                    );
                    assert!(rel < 1e-6, "alpha={al} h={} rel={rel:e}", mat.thickness);
                    let asym = (k - k.transpose()).norm() / k.norm();
                    assert!(asym < 1e-12, "asymmetry {asym:e}");
                }
            }
        }
    }

    /// The energy is `h·U_m + h³·U_b`, so two thicknesses isolate the bending
    /// part exactly: `X_b = (X(h2) − (h2/h1) X(h1)) / (h2³ − h2 h1²)` for
    /// `X ∈ {U, Q, K}`. Checking `Q_b`, `K_b` by finite differences makes sure
    /// the curvature terms (Hessian of n̂) are verified on their own and not
    /// hidden below the membrane part in a norm-relative measure.
    #[test]
    fn bending_terms_checked_in_isolation() {
        let mut rng = XorShift(99);
        let (h1, h2) = (0.1, 0.2);
        let m1 = PlateMaterial {
            thickness: h1,
            ..PlateMaterial::default()
        };
        let m2 = PlateMaterial {
            thickness: h2,
            ..PlateMaterial::default()
        };
        let den = h2 * h2 * h2 - h2 * h1 * h1;
        for (&al, curv) in ANGLES.iter().flat_map(|a| CURVATURES.map(|c| (a, c))) {
            let rot = rng.rotation();
            let origin = Vector3::new(0.2, 0.1, -0.3);
            let p1 = make_plate(1.0, 0.9, al, &rot, origin, m1).with_curvature(curv);
            let p2 = make_plate(1.0, 0.9, al, &rot, origin, m2).with_curvature(curv);
            let e = perturbed(&mut rng, p1.reference(), 1.0);
            let ub = |x: &Vec36| (p2.strain_energy(x) - h2 / h1 * p1.strain_energy(x)) / den;
            let qb = |x: &Vec36| {
                let (mut q1, mut q2) = (Vec36::zeros(), Vec36::zeros());
                p1.elastic_force_into(x, &mut q1);
                p2.elastic_force_into(x, &mut q2);
                (q2 - q1 * (h2 / h1)) / den
            };
            let (mut q1, mut q2, mut k1, mut k2) = (
                Vec36::zeros(),
                Vec36::zeros(),
                Mat36::zeros(),
                Mat36::zeros(),
            );
            p1.force_and_tangent_into(&e, &mut q1, &mut k1);
            p2.force_and_tangent_into(&e, &mut q2, &mut k2);
            let kb = (k2 - k1 * (h2 / h1)) / den;
            let q = qb(&e);
            assert!(ub(&e) > 0.0 && q.norm() > 0.0);
            let h = 1e-6;
            let mut qfd = Vec36::zeros();
            let mut kfd = Mat36::zeros();
            for j in 0..36 {
                let (mut ep, mut em) = (e, e);
                ep[j] += h;
                em[j] -= h;
                qfd[j] = (ub(&ep) - ub(&em)) / (2.0 * h);
                kfd.set_column(j, &((qb(&ep) - qb(&em)) / (2.0 * h)));
            }
            let rel_q = (qfd - q).norm() / q.norm();
            let rel_k = (kfd - kb).norm() / kb.norm();
            println!(
                "FD bending part alone {curv:?} alpha={al:>5}: force rel err {rel_q:.2e}, tangent rel err {rel_k:.2e}"
            );
            assert!(
                rel_q < 1e-6 && rel_k < 1e-6,
                "alpha={al}: {rel_q:e} {rel_k:e}"
            );
        }
    }

    /// The field `r = (λx, y, κ0 x²/2)` is in the element's span: at `x = 0` the stretch is
    /// `|r_x| = λ` and `r_xx·n̂ = κ0`, so the paper's measure gives `κ11 = κ0` and the
    /// stretch-normalized one `κ0/λ`; both give `ε11 = (λ² − 1)/2`.
    #[test]
    fn curvature_measures_on_a_stretched_parabola() {
        let (a, b, lam, k0) = (0.6, 0.4, 1.2, 0.8);
        let (_, _, _, e0) = flat_reference(
            Vector3::zeros(),
            Vector3::new(a, 0.0, 0.0),
            Vector3::new(0.0, b, 0.0),
        );
        let mut e = Vec36::zeros();
        for (node, &(xi, eta)) in NODE_XI_ETA.iter().enumerate() {
            let (x, y) = (a * xi, b * eta);
            let r = Vector3::new(lam * x, y, 0.5 * k0 * x * x);
            let rx = Vector3::new(lam, 0.0, k0 * x);
            let ry = Vector3::new(0.0, 1.0, 0.0);
            e.fixed_rows_mut::<3>(9 * node).copy_from(&r);
            e.fixed_rows_mut::<3>(9 * node + 3).copy_from(&rx);
            e.fixed_rows_mut::<3>(9 * node + 6).copy_from(&ry);
        }
        let mat = PlateMaterial::default();
        for (curv, want) in [
            (Curvature::SecondFundamentalForm, k0),
            (Curvature::StretchNormalized, k0 / lam),
        ] {
            let p = ThinPlate::new(a, b, PI / 2.0, &e0, mat, Quadrature::default())
                .with_curvature(curv);
            for eta in [0.0, 0.3, 1.0] {
                let (eps, kap) = p.membrane_strain_and_curvature(&e, 0.0, eta);
                assert!((eps[0] - 0.5 * (lam * lam - 1.0)).abs() < 1e-12, "{eps}");
                assert!(
                    (kap[0] - want).abs() < 1e-12,
                    "{curv:?}: {} vs {want}",
                    kap[0]
                );
                assert!(kap[1].abs() < 1e-12 && kap[2].abs() < 1e-12, "{kap}");
            }
        }
    }

    #[test]
    fn rigid_motions_are_strain_free() {
        let mut rng = XorShift(4242);
        for &al in &ANGLES {
            let mat = PlateMaterial::default();
            let rot = rng.rotation();
            let p = make_plate(1.0, 0.7, al, &rot, Vector3::new(1.0, 2.0, 3.0), mat);
            let e0 = *p.reference();
            let scale_f = mat.young * mat.thickness; // force for unit strain over unit length
            let scale_u = scale_f * p.area();
            // Translation.
            let c = Vector3::new(0.3, -1.7, 2.2);
            let mut et = e0;
            for node in 0..4 {
                let mut blk = et.fixed_rows_mut::<3>(9 * node);
                blk += c;
            }
            // Finite rotation of 1 rad about a random axis through a random point.
            let axis = Unit::new_normalize(rng.unit());
            let r = Rotation3::from_axis_angle(&axis, 1.0);
            let pivot = Vector3::new(-0.4, 0.9, 0.2);
            let mut er = e0;
            for node in 0..4 {
                let x = e0.fixed_rows::<3>(9 * node).into_owned();
                er.fixed_rows_mut::<3>(9 * node)
                    .copy_from(&(r * (x - pivot) + pivot + c));
                for kind in 1..3 {
                    let gvec = e0.fixed_rows::<3>(9 * node + 3 * kind).into_owned();
                    er.fixed_rows_mut::<3>(9 * node + 3 * kind)
                        .copy_from(&(r * gvec));
                }
            }
            for e in [&e0, &et, &er] {
                let u = p.strain_energy(e);
                let mut q = Vec36::zeros();
                p.elastic_force_into(e, &mut q);
                assert!(u.abs() < 1e-24 * scale_u, "alpha={al} U={u:e}");
                assert!(q.norm() < 1e-12 * scale_f, "alpha={al} |Q|={:e}", q.norm());
                let mut k = Mat36::zeros();
                p.tangent_into(e, &mut k);
                assert!((k - k.transpose()).norm() < 1e-12 * k.norm());
                let (eps, kap) = p.membrane_strain_and_curvature(e, 0.37, 0.81);
                assert!(eps.norm() < 1e-14 && kap.norm() < 1e-12);
                assert!(p.von_mises_gauss_max(e).0 < 1e-12 * mat.young);
            }
            // And a genuinely strained state must not be strain-free (the test can fail).
            let ed = perturbed(&mut rng, &e0, 1.0);
            assert!(p.strain_energy(&ed) > 1e-6 * scale_u);
        }
    }

    #[test]
    fn mass_matrix_total_mass_and_first_moments() {
        let mut rng = XorShift(31337);
        for &al in &ANGLES {
            let mat = PlateMaterial::default();
            let rot = rng.rotation();
            let origin = Vector3::new(0.5, -0.25, 1.0);
            let (a, b) = (1.3, 0.6);
            let p = make_plate(a, b, al, &rot, origin, mat);
            let m = p.mass_matrix();
            assert!((m - m.transpose()).norm() < 1e-15 * m.norm());
            let mass = mat.density * mat.thickness * a * b * al.to_radians().sin();
            let c = rng.unit();
            let mut ut = Vec36::zeros();
            for node in 0..4 {
                ut.fixed_rows_mut::<3>(9 * node).copy_from(&c);
            }
            let mt = (ut.transpose() * m * ut)[0];
            assert!((mt - mass).abs() < 1e-13 * mass, "{mt} vs {mass}");
            // First moment: uᵀ M e0 = m c·x_centroid.
            let e0 = p.reference();
            let al_r = al.to_radians();
            let centroid = origin
                + rot
                    * (Vector3::new(a, 0.0, 0.0)
                        + Vector3::new(b * al_r.cos(), b * al_r.sin(), 0.0))
                    * 0.5;
            let m1 = (ut.transpose() * m * e0)[0];
            assert!((m1 - mass * c.dot(&centroid)).abs() < 1e-12 * mass * centroid.norm());
            // Second moment about the centroid (exact integral needs ≥ cubic accuracy).
            let mut ec = *e0;
            for node in 0..4 {
                let mut blk = ec.fixed_rows_mut::<3>(9 * node);
                blk -= centroid;
            }
            let j = (ec.transpose() * m * ec)[0];
            // ∫|X|² dA over a parallelogram centred at 0: A (|A|² + |B|²)/12.
            let j_exact = mass * (a * a + b * b) / 12.0;
            assert!((j - j_exact).abs() < 1e-12 * j_exact, "{j} vs {j_exact}");
        }
    }

    #[test]
    fn consistent_loads_resultants() {
        let mut rng = XorShift(777);
        for &al in &ANGLES {
            let rot = rng.rotation();
            let origin = Vector3::new(0.1, 0.2, 0.3);
            let (a, b) = (0.8, 1.1);
            let p = make_plate(a, b, al, &rot, origin, PlateMaterial::default());
            let e0 = p.reference();
            let f = Vector3::new(1.0, -2.0, 0.5);
            let area = p.area();
            let ar = al.to_radians();
            let ea = rot * Vector3::new(a, 0.0, 0.0);
            let eb = rot * Vector3::new(b * ar.cos(), b * ar.sin(), 0.0);
            let fs = p.surface_load(f);
            let mut total = Vector3::zeros();
            for node in 0..4 {
                total += fs.fixed_rows::<3>(9 * node);
            }
            assert!((total - f * area).norm() < 1e-13);
            // Virtual work on the reference positions: f·centroid·A.
            let centroid = origin + (ea + eb) * 0.5;
            assert!((fs.dot(e0) - f.dot(&centroid) * area).abs() < 1e-13);
            let edges = [
                (origin, ea, a),
                (origin + ea, eb, b),
                (origin + eb, ea, a),
                (origin, eb, b),
            ];
            for (edge, &(start, dir, len)) in edges.iter().enumerate() {
                let fe = p.edge_load(edge, f);
                let mut total = Vector3::zeros();
                for node in 0..4 {
                    total += fe.fixed_rows::<3>(9 * node);
                }
                assert!((total - f * len).norm() < 1e-13, "edge {edge}");
                let mid = start + dir * 0.5;
                assert!(
                    (fe.dot(e0) - f.dot(&mid) * len).abs() < 1e-13,
                    "edge {edge}"
                );
            }
        }
    }

    /// Nodal coordinates of a field r(X) given in the orthonormal material
    /// frame of a reference with edges a·(1,0), b·(cos α, sin α); `field`
    /// returns (r, ∂r/∂X1, ∂r/∂X2).
    fn nodal_from_field(
        a: f64,
        b: f64,
        alpha: f64,
        field: &dyn Fn(f64, f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>),
    ) -> Vec36 {
        let mut e = Vec36::zeros();
        for (node, &(xi, eta)) in NODE_XI_ETA.iter().enumerate() {
            let (x, y) = (a * xi, b * eta);
            let (r, r1, r2) = field(x + y * alpha.cos(), y * alpha.sin());
            // ∂X/∂x = (1, 0), ∂X/∂y = (cos α, sin α).
            e.fixed_rows_mut::<3>(9 * node).copy_from(&r);
            e.fixed_rows_mut::<3>(9 * node + 3).copy_from(&r1);
            e.fixed_rows_mut::<3>(9 * node + 6)
                .copy_from(&(r1 * alpha.cos() + r2 * alpha.sin()));
        }
        e
    }

    #[test]
    fn constant_strain_patch_on_skewed_element() {
        let mut rng = XorShift(2024);
        for &al in &[76.0f64, 104.0, 60.0] {
            let alpha = al.to_radians();
            let (a, b) = (1.0, 0.7);
            let reference =
                |x1: f64, x2: f64| (Vector3::new(x1, x2, 0.0), Vector3::x(), Vector3::y());
            let e0 = nodal_from_field(a, b, alpha, &reference);
            let p = ThinPlate::new(
                a,
                b,
                alpha,
                &e0,
                PlateMaterial::default(),
                Quadrature::default(),
            );
            // Uniform stretch + shear, then a rotation and a translation.
            let f = nalgebra::Matrix3x2::new(
                1.0 + rng.range(-0.2, 0.2),
                rng.range(-0.2, 0.2),
                rng.range(-0.2, 0.2),
                1.0 + rng.range(-0.2, 0.2),
                0.0,
                0.0,
            );
            let q = rng.rotation();
            let g = q.matrix() * f;
            let c = Vector3::new(0.4, 0.1, -0.3);
            let (g1, g2) = (g.column(0).into_owned(), g.column(1).into_owned());
            let field = move |x1: f64, x2: f64| (c + g1 * x1 + g2 * x2, g1, g2);
            let e = nodal_from_field(a, b, alpha, &field);
            let cg = g.transpose() * g;
            let exact = Vector3::new(
                0.5 * (cg[(0, 0)] - 1.0),
                0.5 * (cg[(1, 1)] - 1.0),
                cg[(0, 1)],
            );
            for _ in 0..10 {
                let (xi, eta) = (rng.next_f64(), rng.next_f64());
                let (eps, kap) = p.membrane_strain_and_curvature(&e, xi, eta);
                assert!((eps - exact).norm() < 1e-12, "alpha={al}: {eps} vs {exact}");
                assert!(kap.norm() < 1e-10, "alpha={al}: kappa {kap}");
            }
            // Uniform state: the von Mises stress is the same at every Gauss point.
            let sig = p.material().plane_stress() * exact;
            let vm = (sig[0] * sig[0] - sig[0] * sig[1] + sig[1] * sig[1] + 3.0 * sig[2] * sig[2])
                .sqrt();
            assert!((p.von_mises_gauss_max(&e).0 - vm).abs() < 1e-9 * vm);
            assert!((p.von_mises_at(&e, 0.2, 0.9) - vm).abs() < 1e-9 * vm);
        }
    }

    #[test]
    fn cylindrical_bending_patch_on_skewed_element() {
        let mut rng = XorShift(55);
        for &al in &[76.0f64, 104.0, 60.0] {
            let alpha = al.to_radians();
            let (a, b) = (1.0, 0.8);
            let reference =
                |x1: f64, x2: f64| (Vector3::new(x1, x2, 0.0), Vector3::x(), Vector3::y());
            let e0 = nodal_from_field(a, b, alpha, &reference);
            let p = ThinPlate::new(
                a,
                b,
                alpha,
                &e0,
                PlateMaterial::default(),
                Quadrature::default(),
            );
            let theta = rng.range(0.0, PI);
            let d = Vector3::new(theta.cos(), theta.sin(), 0.0);
            let dp = Vector3::new(-theta.sin(), theta.cos(), 0.0);
            let mut errs = Vec::new();
            // Same sample points for every radius so the error ratios are clean.
            let pts: Vec<(f64, f64)> = (0..20).map(|_| (rng.next_f64(), rng.next_f64())).collect();
            for &radius in &[10.0f64, 20.0, 40.0, 80.0] {
                // Isometric bending about the in-plane axis d⊥: zero membrane strain,
                // curvature tensor (1/R) d dᵀ in the material frame.
                let field = move |x1: f64, x2: f64| {
                    let u = x1 * d.x + x2 * d.y;
                    let v = x1 * dp.x + x2 * dp.y;
                    let (s, c) = (u / radius).sin_cos();
                    let r = d * (radius * s) + dp * v + Vector3::z() * (radius * (1.0 - c));
                    let ru = d * c + Vector3::z() * s;
                    (r, ru * d.x + dp * dp.x, ru * d.y + dp * dp.y)
                };
                let e = nodal_from_field(a, b, alpha, &field);
                let exact = Vector3::new(d.x * d.x, d.y * d.y, 2.0 * d.x * d.y) / radius;
                let mut worst: f64 = 0.0;
                let mut worst_eps: f64 = 0.0;
                for &(xi, eta) in &pts {
                    let (eps, kap) = p.membrane_strain_and_curvature(&e, xi, eta);
                    worst = worst.max((kap - exact).norm() * radius);
                    worst_eps = worst_eps.max(eps.norm());
                }
                println!(
                    "cylindrical bending alpha={al} R={radius}: rel curvature err {worst:.3e}, |eps| {worst_eps:.3e}"
                );
                // Adini contains all cubics: second-derivative error O((L/R)²) relative.
                assert!(
                    worst < 0.5 / (radius * radius),
                    "alpha={al} R={radius}: {worst:e}"
                );
                errs.push(worst);
            }
            // Second-order convergence in L/R: observed order tends to 2.
            let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            println!("cylindrical bending alpha={al}: observed orders {orders:.3?}");
            assert!(orders.iter().all(|&o| (o - 2.0).abs() < 0.1), "{orders:?}");
        }
    }

    // ---------------------------------------------------------------------
    // Kirchhoff plate validation with a small dense assembly.
    // ---------------------------------------------------------------------

    /// Centre deflection (along the rotated z axis) of a unit square plate,
    /// n×n mesh, uniform pressure, linear solve at the reference state. The
    /// whole problem is rotated by `rot`; the constraints are imposed on the
    /// components in the rotated frame, so the answer must not depend on `rot`.
    fn square_plate_centre_deflection(
        n: usize,
        clamped: bool,
        rot: &Rotation3<f64>,
        q: f64,
    ) -> (f64, DVector<f64>) {
        let mat = PlateMaterial {
            young: 1e6,
            poisson: 0.3,
            thickness: 0.01,
            density: 1.0,
        };
        let side = 1.0;
        let hlen = side / n as f64;
        let nn = n + 1;
        let ndof = 9 * nn * nn;
        let rm = *rot.matrix();
        let mut kg = DMatrix::<f64>::zeros(ndof, ndof);
        let mut fg = DVector::<f64>::zeros(ndof);
        // Element-level frame change: local = Rᵀ global for every 3-vector.
        let mut t = Mat36::zeros();
        for blk in 0..12 {
            t.fixed_view_mut::<3, 3>(3 * blk, 3 * blk).copy_from(&rm);
        }
        let mut ke = Mat36::zeros();
        let mut qe = Vec36::zeros();
        for j in 0..n {
            for i in 0..n {
                let origin = rm * Vector3::new(i as f64 * hlen, j as f64 * hlen, 0.0);
                let (a, b, al, e0) = flat_reference(
                    origin,
                    rm * Vector3::new(hlen, 0.0, 0.0),
                    rm * Vector3::new(0.0, hlen, 0.0),
                );
                let el = ThinPlate::new(a, b, al, &e0, mat, Quadrature::default());
                el.force_and_tangent_into(&e0, &mut qe, &mut ke);
                assert!(qe.norm() < 1e-12);
                let kl = t.transpose() * ke * t;
                let fl = t.transpose() * el.surface_load(rm * Vector3::new(0.0, 0.0, q));
                let nodes = [
                    j * nn + i,
                    j * nn + i + 1,
                    (j + 1) * nn + i + 1,
                    (j + 1) * nn + i,
                ];
                for (la, &ga) in nodes.iter().enumerate() {
                    for da in 0..9 {
                        fg[9 * ga + da] += fl[9 * la + da];
                        for (lb, &gb) in nodes.iter().enumerate() {
                            for db in 0..9 {
                                kg[(9 * ga + da, 9 * gb + db)] += kl[(9 * la + da, 9 * lb + db)];
                            }
                        }
                    }
                }
            }
        }
        // Offsets inside a node: r = 0..3, r_x = 3..6, r_y = 6..9; component 2 is out of plane.
        let mut fixed = vec![false; ndof];
        for j in 0..nn {
            for i in 0..nn {
                let base = 9 * (j * nn + i);
                // The linear problem decouples; remove all in-plane DOFs.
                for off in [0, 1, 3, 4, 6, 7] {
                    fixed[base + off] = true;
                }
                let on_x_edge = i == 0 || i == n; // edges x = const: along-edge is y
                let on_y_edge = j == 0 || j == n; // edges y = const: along-edge is x
                if on_x_edge || on_y_edge {
                    fixed[base + 2] = true;
                }
                if on_x_edge {
                    fixed[base + 8] = true;
                    if clamped {
                        fixed[base + 5] = true;
                    }
                }
                if on_y_edge {
                    fixed[base + 5] = true;
                    if clamped {
                        fixed[base + 8] = true;
                    }
                }
            }
        }
        let free: Vec<usize> = (0..ndof).filter(|&d| !fixed[d]).collect();
        let nf = free.len();
        let kr = DMatrix::from_fn(nf, nf, |r, c| kg[(free[r], free[c])]);
        let fr = DVector::from_fn(nf, |r, _| fg[free[r]]);
        let ur = kr
            .lu()
            .solve(&fr)
            .expect("reduced stiffness must be regular");
        let mut u = DVector::zeros(ndof);
        for (r, &d) in free.iter().enumerate() {
            u[d] = ur[r];
        }
        let centre = (n / 2) * nn + n / 2;
        (u[9 * centre + 2], u)
    }

    #[test]
    fn kirchhoff_square_plate_matches_reference_errors() {
        let mat_d = {
            let m = PlateMaterial {
                young: 1e6,
                poisson: 0.3,
                thickness: 0.01,
                density: 1.0,
            };
            m.flexural_rigidity()
        };
        let q = 1e-3;
        let id = Rotation3::identity();
        // (n, clamped, coefficient, expected error in % from the reference implementation)
        let cases = [
            (4, false, 0.0040624, 6.54),
            (8, false, 0.0040624, 1.65),
            (4, true, 0.0012653, 10.9),
            (8, true, 0.0012653, 3.05),
        ];
        for &(n, clamped, coef, expected) in &cases {
            let (w, _) = square_plate_centre_deflection(n, clamped, &id, q);
            let w_ref = coef * q / mat_d;
            let err = 100.0 * (w - w_ref) / w_ref;
            println!(
                "{} {n}x{n}: w_centre = {w:.6e}, Kirchhoff = {w_ref:.6e}, error = {err:+.3}% (reference impl {expected:+.2}%)",
                if clamped {
                    "clamped"
                } else {
                    "simply supported"
                }
            );
            assert!(
                (err - expected).abs() < 0.05,
                "error {err:.4}% vs expected {expected}%"
            );
        }
    }

    #[test]
    fn kirchhoff_plate_invariant_under_3d_rotation() {
        let mut rng = XorShift(8080);
        let q = 1e-3;
        let (w0, u0) = square_plate_centre_deflection(4, false, &Rotation3::identity(), q);
        for _ in 0..2 {
            let rot = rng.rotation();
            let (w, u) = square_plate_centre_deflection(4, false, &rot, q);
            let rel = (w - w0).abs() / w0.abs();
            let rel_u = (&u - &u0).norm() / u0.norm();
            println!(
                "rotated SS 4x4: w = {w:.12e} vs {w0:.12e}, rel {rel:.2e}, field rel {rel_u:.2e}"
            );
            assert!(rel < 1e-9 && rel_u < 1e-9);
        }
    }
}
