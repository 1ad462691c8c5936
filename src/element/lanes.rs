//! The plate's strain energy and elastic force over four Gauss points at a time.
//!
//! The residual of every flexible solve is a sum of this kernel over the elements, and its cost
//! is the energy density at each Gauss point: cross products, norms, square roots and
//! divisions on 3-vectors, which do not fill a vector register one point at a time. Here the
//! stiffness Gauss points are grouped by four (structure of arrays: each scalar of the density
//! is a [`F4`] holding it at four points), so each operation is one AVX2 instruction for four
//! points. A last group that is not full is padded with copies of its first point at weight
//! zero.
//!
//! The formulas are those of [`super::plate::ThinPlate`]'s scalar density (the tangent still
//! uses that one); `plate.rs`'s tests check the two against each other, the force against
//! central differences of the energy, and the CPU variants for bit identity.

use nalgebra::{Matrix3, Vector3};

use super::plate::{Curvature, Vec36};
use super::shape::Shape12;

/// Four lanes of `f64` (one per Gauss point of a group).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct F4(pub [f64; 4]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                F4([
                    self.0[0] $op o.0[0],
                    self.0[1] $op o.0[1],
                    self.0[2] $op o.0[2],
                    self.0[3] $op o.0[3],
                ])
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl std::ops::AddAssign for F4 {
    #[inline(always)]
    fn add_assign(&mut self, o: F4) {
        *self = *self + o;
    }
}

impl F4 {
    #[inline(always)]
    fn splat(x: f64) -> F4 {
        F4([x; 4])
    }
    #[inline(always)]
    fn sqrt(self) -> F4 {
        F4(self.0.map(f64::sqrt))
    }
    /// The sum of the lanes, in lane order.
    #[inline(always)]
    fn sum(self) -> f64 {
        ((self.0[0] + self.0[1]) + self.0[2]) + self.0[3]
    }
}

type V3 = [F4; 3];

#[inline(always)]
fn dot(a: &V3, b: &V3) -> F4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn scale(a: &V3, s: F4) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `m x` for a constant 3×3 matrix (its entries splatted, row-major).
#[inline(always)]
fn mat_vec(m: &[[F4; 3]; 3], x: &V3) -> V3 {
    [dot(&m[0], x), dot(&m[1], x), dot(&m[2], x)]
}

/// Four stiffness Gauss points: weights (× the area Jacobian; 0 for padding), the derivative
/// rows `S_x, S_y, S_xx, S_yy, S_xy` and the reference triples.
#[derive(Clone, Debug)]
pub(super) struct GaussLanes {
    w: F4,
    d: [[F4; 12]; 5],
    t0: V3,
    k0: V3,
}

/// One Gauss point as the lanes take it: `(weight, rows, t0, k0)`.
pub(super) type PointData<'a> = (f64, &'a [Shape12; 5], Vector3<f64>, Vector3<f64>);

/// The points grouped by four, in order; the last group padded with its first point at weight 0.
pub(super) fn group(points: &[PointData]) -> Vec<GaussLanes> {
    points
        .chunks(4)
        .map(|chunk| {
            let pick = |l: usize| {
                if l < chunk.len() {
                    &chunk[l]
                } else {
                    &chunk[0]
                }
            };
            let lanes = |f: &dyn Fn(&PointData) -> f64| F4([0, 1, 2, 3].map(|l| f(pick(l))));
            let mut d = [[F4::default(); 12]; 5];
            for (p, row) in d.iter_mut().enumerate() {
                for (k, x) in row.iter_mut().enumerate() {
                    *x = lanes(&|pt| pt.1[p][k]);
                }
            }
            GaussLanes {
                w: F4([0, 1, 2, 3].map(|l| if l < chunk.len() { chunk[l].0 } else { 0.0 })),
                d,
                t0: [0, 1, 2].map(|i| lanes(&|pt| pt.2[i])),
                k0: [0, 1, 2].map(|i| lanes(&|pt| pt.3[i])),
            }
        })
        .collect()
}

fn splat3(m: &Matrix3<f64>) -> [[F4; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| F4::splat(m[(i, j)])))
}

/// `U(e)` and, with `FORCE`, `Q_s = ∂U/∂e` written into `out` (overwritten; untouched
/// without `FORCE`). `d_mem`, `d_bend` are the element's covariant membrane and bending
/// matrices.
#[inline(always)]
pub(super) fn energy_and_force<const FORCE: bool>(
    lanes: &[GaussLanes],
    curvature: Curvature,
    d_mem: &Matrix3<f64>,
    d_bend: &Matrix3<f64>,
    e: &Vec36,
    out: &mut Vec36,
) -> f64 {
    let (dm, db) = (splat3(d_mem), splat3(d_bend));
    let normalized = curvature == Curvature::StretchNormalized;
    let (half, one) = (F4::splat(0.5), F4::splat(1.0));
    let ev: [f64; 36] = std::array::from_fn(|i| e[i]);
    let mut energy = F4::default();
    let mut acc = [F4::default(); 36];
    for gl in lanes {
        // g_p = Σ_k S_p[k] e_k at the four points.
        let mut g = [[F4::default(); 3]; 5];
        for (p, gp) in g.iter_mut().enumerate() {
            for k in 0..12 {
                let s = gl.d[p][k];
                for (c, x) in gp.iter_mut().enumerate() {
                    *x += s * F4::splat(ev[3 * k + c]);
                }
            }
        }
        let (rx, ry) = (g[0], g[1]);
        let c = cross(&rx, &ry);
        let inv_cn = one / dot(&c, &c).sqrt();
        // A degenerate configuration (r_x parallel to r_y) gives NaN, as the scalar density.
        let n = scale(&c, inv_cn);
        let (rxx, ryy) = (dot(&rx, &rx), dot(&ry, &ry));
        let t = [
            half * rxx - gl.t0[0],
            half * ryy - gl.t0[1],
            half * dot(&rx, &ry) - gl.t0[2],
        ];
        let u = [dot(&g[2], &n), dot(&g[3], &n), dot(&g[4], &n)];
        let (inv_lx, inv_ly, f2) = if normalized {
            let (ix, iy) = (one / rxx.sqrt(), one / ryy.sqrt());
            (ix, iy, (ix * iy).sqrt())
        } else {
            (one, one, one)
        };
        let f = [inv_lx, inv_ly, f2];
        let k = [
            f[0] * u[0] - gl.k0[0],
            f[1] * u[1] - gl.k0[1],
            f[2] * u[2] - gl.k0[2],
        ];
        let sm = mat_vec(&dm, &t);
        let sb = mat_vec(&db, &k);
        energy += gl.w * (half * (dot(&t, &sm) + dot(&k, &sb)));
        if !FORCE {
            continue;
        }
        let s = [sb[0] * f[0], sb[1] * f[1], sb[2] * f[2]];
        // ∂(v·n̂)/∂c = (I − n̂n̂ᵀ) v / |c| with v = Σ s_i r_{2+i} held fixed.
        let v = add(
            &add(&scale(&g[2], s[0]), &scale(&g[3], s[1])),
            &scale(&g[4], s[2]),
        );
        let nv = dot(&n, &v);
        let wc = [
            (v[0] - n[0] * nv) * inv_cn,
            (v[1] - n[1] * nv) * inv_cn,
            (v[2] - n[2] * nv) * inv_cn,
        ];
        let hs = half * sm[2];
        let mut gx = add(&add(&scale(&rx, sm[0]), &scale(&ry, hs)), &cross(&ry, &wc));
        let mut gy = add(&add(&scale(&ry, sm[1]), &scale(&rx, hs)), &cross(&wc, &rx));
        if normalized {
            // Through the stretch factors: c_x = −(su_0/l_x² + ½ su_2 f_2/l_x) along ê_x, and the
            // same in y (∂f_0/∂r_x = −ê_x/l_x², ∂f_2/∂r_x = −½ f_2 ê_x/l_x).
            let su = [sb[0] * u[0], sb[1] * u[1], sb[2] * u[2]];
            let zero = F4::default();
            let cx = zero - (su[0] * inv_lx * inv_lx + half * su[2] * f2 * inv_lx);
            let cy = zero - (su[1] * inv_ly * inv_ly + half * su[2] * f2 * inv_ly);
            gx = add(&gx, &scale(&rx, cx * inv_lx));
            gy = add(&gy, &scale(&ry, cy * inv_ly));
        }
        let grad = [gx, gy, scale(&n, s[0]), scale(&n, s[1]), scale(&n, s[2])];
        // Q[3k + c] += Σ_p w g_p[c] S_p[k].
        let gw: [V3; 5] = grad.map(|gp| scale(&gp, gl.w));
        for k in 0..12 {
            for c in 0..3 {
                let mut x = acc[3 * k + c];
                for (g, d) in gw.iter().zip(&gl.d) {
                    x += g[c] * d[k];
                }
                acc[3 * k + c] = x;
            }
        }
    }
    if FORCE {
        for (o, a) in out.iter_mut().zip(&acc) {
            *o = a.sum();
        }
    }
    energy.sum()
}
