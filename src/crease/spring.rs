//! Fold angle of a crease and the nonlinear torsional crease spring acting on
//! the gradient coordinates of two ANCF plate facets.
//!
//! # Coordinates
//! At a crease node couple, facet *i* contributes its gradient vectors
//! `p1 = r_x^i`, `p2 = r_y^i` and facet *j* contributes `q1 = r_x^j`,
//! `q2 = r_y^j`.  All functions take
//!
//! ```text
//! x = [p1, p2, q1, q2] ∈ R^12   (x[0..3] = p1, x[3..6] = p2, x[6..9] = q1, x[9..12] = q2)
//! ```
//!
//! and `tangent ∈ 0..4` names the block of `x` that is the along-crease
//! gradient `t`.  The unnormalised facet normals are `n_i = p1 × p2`,
//! `n_j = q1 × q2` (paper Eq. 6).  All 12 coordinates are treated as
//! independent: in the model `t` is shared by both facets, but the assembly
//! sums the partial derivatives of the shared copies, which yields the total
//! derivative.  Hence derivatives here are partials with respect to the 12
//! entries of `x`; the dependence through `t/|t|` is attributed to block
//! `tangent` only.
//!
//! # Why not the paper's formula
//! The paper (Eq. 5) uses `cos θ = −n̂_i·n̂_j` and its derivative (Eq. 7)
//! divides by `sin θ`.  That is singular exactly at `θ = π` (flat crease, the
//! state where deployment ends, so it is reached in every deployment
//! simulation) and as `θ → 0`, and `acos` cannot distinguish `θ` from
//! `2π − θ`, so a crease pushed through flat is silently reflected back.
//!
//! Here a signed angle is used instead:
//!
//! ```text
//! y = (n_i × n_j)·t / |t|,   X = n_i·n_j,   γ = atan2(y, X) ∈ (−π, π],
//! θ = π − s·γ
//! ```
//!
//! `atan2` is invariant to the common positive factor `|n_i||n_j|`, so no
//! normalisation of the normals is needed (and none has to be
//! differentiated).  When `t` lies in both facet planes, `n_i × n_j` is
//! parallel to `t`, so `y = ±|n_i × n_j|` and `X² + y² = |n_i|²|n_j|² > 0`:
//! the angle and all its derivatives are smooth everywhere including `θ = π`.
//! The only discontinuity is the branch cut of `atan2` at `γ = ±π`, i.e.
//! `θ = 0 ≡ 2π` (facets folded flat onto each other), where the value jumps
//! by 2π but the derivatives remain continuous.
//!
//! # Sign convention
//! `orientation = s = ±1` is supplied by the caller such that the folded
//! reference state has `θ ∈ (0, π)`.  With `s = +1`, `θ < π` exactly when
//! `(n_i × n_j)·t > 0`; with `s = −1` when it is `< 0`.  Flipping `s` maps
//! `θ ↦ 2π − θ`.  Reversing the direction of `t`, or the sign of one normal
//! (swapping `p1, p2`), has the same effect as flipping `s`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Fold angle with its exact first and second partial derivatives with
/// respect to `x = [p1, p2, q1, q2]`.
#[derive(Clone, Debug)]
pub struct FoldAngle {
    /// `π − s·atan2(y, X)`: flat crease is `π`; the range is `[0, 2π)` for
    /// `s = +1` and `(0, 2π]` for `s = −1` (branch cut at `0 ≡ 2π`).
    pub theta: f64,
    /// ∂θ/∂x.
    pub grad: SVector<f64, 12>,
    /// ∂²θ/∂x² (symmetric).
    pub hess: SMatrix<f64, 12, 12>,
}

#[inline]
fn blk(x: &SVector<f64, 12>, b: usize) -> Vector3<f64> {
    Vector3::new(x[3 * b], x[3 * b + 1], x[3 * b + 2])
}

/// Cross-product matrix: `skew(a) * b = a × b`.
#[inline]
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// What θ and its derivatives are built from: the gradients `p1, p2` (facet i) and `q1, q2`
/// (facet j), the normals `n_i = p1 × p2`, `n_j = q1 × q2`, `w = n_i × n_j`, the along-crease
/// gradient's length `r = |t|`, direction `u = t/r` and projector `I − u uᵀ`, and the atan2
/// arguments `a = X = n_i·n_j`, `b = y = w·t/r` (the rounding of [`fold_angle_value`]).
struct Frame {
    p1: Vector3<f64>,
    p2: Vector3<f64>,
    q1: Vector3<f64>,
    q2: Vector3<f64>,
    ni: Vector3<f64>,
    nj: Vector3<f64>,
    wv: Vector3<f64>,
    r: f64,
    u: Vector3<f64>,
    proj: Matrix3<f64>,
    a: f64,
    b: f64,
}

impl Frame {
    fn new(x: &SVector<f64, 12>, tangent: usize) -> Frame {
        assert!(tangent < 4, "tangent must be in 0..4");
        let (p1, p2, q1, q2) = (blk(x, 0), blk(x, 1), blk(x, 2), blk(x, 3));
        let ni = p1.cross(&p2);
        let nj = q1.cross(&q2);
        let t = blk(x, tangent);
        let r = t.norm();
        let u = t / r;
        let wv = ni.cross(&nj);
        Frame {
            p1,
            p2,
            q1,
            q2,
            ni,
            nj,
            wv,
            r,
            u,
            proj: Matrix3::identity() - u * u.transpose(),
            a: ni.dot(&nj),
            b: wv.dot(&t) / r,
        }
    }
}

/// `(y, X)` with `y = (n_i × n_j)·t/|t|`, `X = n_i·n_j`.
#[inline]
fn atan2_args(x: &SVector<f64, 12>, tangent: usize) -> (f64, f64) {
    assert!(tangent < 4, "tangent must be in 0..4");
    let ni = blk(x, 0).cross(&blk(x, 1));
    let nj = blk(x, 2).cross(&blk(x, 3));
    let t = blk(x, tangent);
    (ni.cross(&nj).dot(&t) / t.norm(), ni.dot(&nj))
}

/// Value only of the signed fold angle `θ = π − s·atan2(y, X)` (see module
/// docs).  Cheap: no derivatives.
pub fn fold_angle_value(x: &SVector<f64, 12>, tangent: usize, orientation: f64) -> f64 {
    let (y, xx) = atan2_args(x, tangent);
    std::f64::consts::PI - orientation * y.atan2(xx)
}

/// The paper's Eq. 5, `θ = acos(−n̂_i·n̂_j) ∈ [0, π]`, kept for comparison
/// only.  It cannot represent `θ > π` and is ill-conditioned near `0` and `π`
/// (the argument is clamped to `[−1, 1]` so roundoff does not produce NaN).
pub fn fold_angle_eq5(x: &SVector<f64, 12>) -> f64 {
    let ni = blk(x, 0).cross(&blk(x, 1));
    let nj = blk(x, 2).cross(&blk(x, 3));
    (-ni.dot(&nj) / (ni.norm() * nj.norm()))
        .clamp(-1.0, 1.0)
        .acos()
}

/// Gradient and Hessian of the multilinear function
/// `F = (p1 × p2)ᵀ B (q1 × q2)` with constant `B`.
///
/// Both atan2 arguments reduce to this form (`X`: `B = I`; `y` for frozen
/// `u = t/|t|`: `B = −[u]×`, since `a·(b × u) = aᵀ(−[u]×)b`).  `F` is linear
/// in each of the four vectors, so the diagonal Hessian blocks vanish.
fn multilinear(
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q1: &Vector3<f64>,
    q2: &Vector3<f64>,
    b: &Matrix3<f64>,
    grad: &mut SVector<f64, 12>,
    hess: &mut SMatrix<f64, 12, 12>,
) {
    *grad = multilinear_grad(p1, p2, q1, q2, b);
    let v = b * q1.cross(q2); // ∂F/∂n_i
    let w = b.transpose() * p1.cross(p2); // ∂F/∂n_j

    let (sp1, sp2, sq1, sq2) = (skew(p1), skew(p2), skew(q1), skew(q2));
    // ∂n_i/∂p1 = −[p2]×, ∂n_i/∂p2 = [p1]×, ∂n_j/∂q1 = −[q2]×, ∂n_j/∂q2 = [q1]×.
    let upper: [(usize, usize, Matrix3<f64>); 6] = [
        (0, 1, -skew(&v)),
        (0, 2, -(sp2 * b * sq2)),
        (0, 3, sp2 * b * sq1),
        (1, 2, sp1 * b * sq2),
        (1, 3, -(sp1 * b * sq1)),
        (2, 3, -skew(&w)),
    ];
    hess.fill(0.0);
    for (r, c, m) in upper.iter() {
        hess.fixed_view_mut::<3, 3>(3 * r, 3 * c).copy_from(m);
        hess.fixed_view_mut::<3, 3>(3 * c, 3 * r)
            .copy_from(&m.transpose());
    }
}

/// Gradient of `F = (p1 × p2)ᵀ B (q1 × q2)` (the first half of [`multilinear`]).
fn multilinear_grad(
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q1: &Vector3<f64>,
    q2: &Vector3<f64>,
    b: &Matrix3<f64>,
) -> SVector<f64, 12> {
    let ni = p1.cross(p2);
    let nj = q1.cross(q2);
    let v = b * nj;
    let w = b.transpose() * ni;
    let mut grad = SVector::<f64, 12>::zeros();
    grad.fixed_rows_mut::<3>(0).copy_from(&p2.cross(&v));
    grad.fixed_rows_mut::<3>(3).copy_from(&v.cross(p1));
    grad.fixed_rows_mut::<3>(6).copy_from(&q2.cross(&w));
    grad.fixed_rows_mut::<3>(9).copy_from(&w.cross(q1));
    grad
}

/// Signed fold angle and its gradient, without the Hessian (residual-only evaluations): the
/// same θ and ∂θ/∂x as [`fold_angle`], in a fraction of its work.
pub fn fold_angle_gradient(
    x: &SVector<f64, 12>,
    tangent: usize,
    orientation: f64,
) -> (f64, SVector<f64, 12>) {
    let Frame {
        p1,
        p2,
        q1,
        q2,
        wv,
        r,
        u,
        proj,
        a,
        b,
        ..
    } = Frame::new(x, tangent);
    let ga = multilinear_grad(&p1, &p2, &q1, &q2, &Matrix3::identity());
    let mut gb = multilinear_grad(&p1, &p2, &q1, &q2, &(-skew(&u)));
    {
        let mut g = gb.fixed_rows_mut::<3>(3 * tangent);
        g += proj * wv / r;
    }
    let rho = a * a + b * b;
    let gamma = b.atan2(a);
    let s = orientation;
    (
        std::f64::consts::PI - s * gamma,
        (gb * a - ga * b) * (-s / rho),
    )
}

/// Crease spring generalised force `q = M ∂θ/∂x` only (see [`spring_force_tangent`]); returns
/// θ. `moment` is evaluated by the caller at θ, so it is passed as a function.
pub fn spring_force(
    x: &SVector<f64, 12>,
    tangent: usize,
    orientation: f64,
    moment: impl FnOnce(f64) -> f64,
    q: &mut SVector<f64, 12>,
) -> f64 {
    let (theta, grad) = fold_angle_gradient(x, tangent, orientation);
    *q = grad * moment(theta);
    theta
}

/// Signed fold angle with exact analytic gradient and Hessian
/// (see module docs for formulation, ordering of `x` and sign convention).
///
/// Requires `|t| > 0` and `X² + y² > 0` (true whenever `t` lies in both facet
/// planes and the facets are non-degenerate).
pub fn fold_angle(x: &SVector<f64, 12>, tangent: usize, orientation: f64) -> FoldAngle {
    let Frame {
        p1,
        p2,
        q1,
        q2,
        ni,
        nj,
        wv,
        r,
        u,
        proj,
        a,
        b,
    } = Frame::new(x, tangent);

    // a = X = n_i·n_j.
    let mut ga = SVector::<f64, 12>::zeros();
    let mut ha = SMatrix::<f64, 12, 12>::zeros();
    multilinear(&p1, &p2, &q1, &q2, &Matrix3::identity(), &mut ga, &mut ha);

    // b = y = w·u with w = n_i × n_j.  Differentiate as a function of the
    // four vectors plus an extra independent copy of t (through u = t/|t|),
    // then fold the extra copy into block `tangent` (chain rule for z = E x).
    let mut gb = SVector::<f64, 12>::zeros();
    let mut hb = SMatrix::<f64, 12, 12>::zeros();
    multilinear(&p1, &p2, &q1, &q2, &(-skew(&u)), &mut gb, &mut hb);

    // ∂u/∂t = P/r with P = I − u uᵀ.
    let gt = proj * wv / r; // ∂y/∂t (through u only)
    let wu = wv.dot(&u);
    let htt = (-(wv * u.transpose() + u * wv.transpose()) - Matrix3::identity() * wu
        + u * u.transpose() * (3.0 * wu))
        / (r * r);
    // Jacobian blocks of w = n_i × n_j: dw = −[n_j]× dn_i + [n_i]× dn_j.
    let (sni, snj) = (skew(&ni), skew(&nj));
    let jw: [Matrix3<f64>; 4] = [
        snj * skew(&p2),
        -(snj * skew(&p1)),
        -(sni * skew(&q2)),
        sni * skew(&q1),
    ];
    let k0 = 3 * tangent;
    // Mixed block ∂²y/∂(block v)∂t = J_w[v]ᵀ P / r, added into column/row
    // block `tangent`; the diagonal (t,t) contribution lands in (tangent,tangent).
    for (vb, jv) in jw.iter().enumerate() {
        let m = jv.transpose() * proj / r;
        let mut cview = hb.fixed_view_mut::<3, 3>(3 * vb, k0);
        cview += m;
        let mut rview = hb.fixed_view_mut::<3, 3>(k0, 3 * vb);
        rview += m.transpose();
    }
    {
        let mut d = hb.fixed_view_mut::<3, 3>(k0, k0);
        d += htt;
    }
    {
        let mut g = gb.fixed_rows_mut::<3>(k0);
        g += gt;
    }

    // γ = atan2(b, a); ∇γ = (a∇b − b∇a)/ρ and the symmetric form of its
    // derivative (the antisymmetric outer-product terms cancel exactly).
    let rho = a * a + b * b;
    let gamma = b.atan2(a);
    let ggam = (gb * a - ga * b) / rho;
    let sym = ga * gb.transpose() + gb * ga.transpose();
    let hgam = (hb * a - ha * b) / rho
        + ((ga * ga.transpose() - gb * gb.transpose()) * (2.0 * a * b) - sym * (a * a - b * b))
            / (rho * rho);

    let s = orientation;
    FoldAngle {
        theta: std::f64::consts::PI - s * gamma,
        grad: ggam * (-s),
        hess: hgam * (-s),
    }
}

/// Crease spring generalised force and tangent stiffness at one node couple.
///
/// With `M = moment` (total moment carried by this node couple: moment per
/// length × tributary length, supplied by the caller as a function of θ) and
/// `dM/dθ = dmoment_dtheta`, writes (paper Eq. 4, Eq. 10, with the signed
/// angle of [`fold_angle`]):
///
/// ```text
/// q = M ∂θ/∂x,     k = dM/dθ ∂θ/∂x ∂θ/∂xᵀ + M ∂²θ/∂x²
/// ```
///
/// `q` is the gradient of the spring energy `V(θ(x))` when `M = dV/dθ`, and
/// `k` its Hessian.  Both outputs are overwritten.  Returns θ.
#[allow(clippy::too_many_arguments)]
pub fn spring_force_tangent(
    x: &SVector<f64, 12>,
    tangent: usize,
    orientation: f64,
    moment: f64,
    dmoment_dtheta: f64,
    q: &mut SVector<f64, 12>,
    k: &mut SMatrix<f64, 12, 12>,
) -> f64 {
    let fa = fold_angle(x, tangent, orientation);
    *q = fa.grad * moment;
    *k = fa.grad * fa.grad.transpose() * dmoment_dtheta + fa.hess * moment;
    fa.theta
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Quaternion, UnitQuaternion};
    use std::f64::consts::PI;

    /// xorshift64* — deterministic, dependency-free.
    struct Rng(u64);
    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, a: f64, b: f64) -> f64 {
            a + (b - a) * self.uniform()
        }
        fn normal(&mut self) -> f64 {
            let u1 = self.uniform().max(1e-300);
            let u2 = self.uniform();
            (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
        }
        fn rotation(&mut self) -> Matrix3<f64> {
            let q = Quaternion::new(self.normal(), self.normal(), self.normal(), self.normal());
            UnitQuaternion::from_quaternion(q)
                .to_rotation_matrix()
                .into_inner()
        }
        fn sign(&mut self) -> f64 {
            if self.uniform() < 0.5 {
                -1.0
            } else {
                1.0
            }
        }
    }

    fn set(x: &mut SVector<f64, 12>, b: usize, v: &Vector3<f64>) {
        x.fixed_rows_mut::<3>(3 * b).copy_from(v);
    }

    /// Two facets sharing a crease along `t`, facet i spanned by (t, a_i),
    /// facet j by (t, a_j), with a_j = a_i rotated by `theta` about +t, in a
    /// random rigid frame.  The normals are oriented consistently with a flat
    /// sheet (n_i ∝ a_i × t, n_j ∝ t × a_j, equal when a_j = −a_i), and the
    /// `tangent` slot is a positive multiple of +t, so with orientation
    /// s = −1 the true fold angle is exactly `theta` (θ = π flat, θ → 0
    /// folded onto itself).  With `stretch`, every gradient vector gets a
    /// random length and the in-plane transverse ones a random shear along t.
    fn geometric(rng: &mut Rng, theta: f64, tangent: usize, stretch: bool) -> SVector<f64, 12> {
        let rot = rng.rotation();
        let t = rot * Vector3::z();
        let ai = rot * Vector3::x();
        let aj = rot * Vector3::new(theta.cos(), theta.sin(), 0.0);
        let sc = |rng: &mut Rng| if stretch { rng.range(0.3, 3.0) } else { 1.0 };
        let sh = |rng: &mut Rng| if stretch { rng.range(-1.0, 1.0) } else { 0.0 };
        let mut x = SVector::<f64, 12>::zeros();
        // Facet i: which of p1/p2 runs along the crease.
        let ki = if tangent < 2 {
            tangent
        } else {
            (rng.uniform() < 0.5) as usize
        };
        let ti = t * sc(rng);
        let di = ai * sc(rng) + t * sh(rng);
        if ki == 1 {
            set(&mut x, 0, &di); // p1 × p2 = di × t ∝ a_i × t
            set(&mut x, 1, &ti);
        } else {
            set(&mut x, 0, &ti); // t × (−di) ∝ a_i × t
            set(&mut x, 1, &(-di));
        }
        let kj = if tangent >= 2 {
            tangent
        } else {
            2 + (rng.uniform() < 0.5) as usize
        };
        let tj = t * sc(rng);
        let dj = aj * sc(rng) + t * sh(rng);
        if kj == 2 {
            set(&mut x, 2, &tj); // t × dj ∝ t × a_j
            set(&mut x, 3, &dj);
        } else {
            set(&mut x, 2, &(-dj)); // (−dj) × t ∝ t × a_j
            set(&mut x, 3, &tj);
        }
        x
    }

    fn random_x(rng: &mut Rng) -> SVector<f64, 12> {
        SVector::<f64, 12>::from_fn(|_, _| rng.normal())
    }

    fn wrap(d: f64) -> f64 {
        d - 2.0 * PI * (d / (2.0 * PI)).round()
    }

    /// Central differences of the value.  Differences are wrapped to
    /// (−π, π] because θ jumps by 2π across the branch cut θ = 0 ≡ 2π while
    /// being smooth modulo 2π; this matters for the tests within 1e-6 of 0/2π.
    fn fd_grad(x: &SVector<f64, 12>, tan: usize, s: f64, h: f64) -> SVector<f64, 12> {
        SVector::<f64, 12>::from_fn(|k, _| {
            let (mut xp, mut xm) = (*x, *x);
            xp[k] += h;
            xm[k] -= h;
            wrap(fold_angle_value(&xp, tan, s) - fold_angle_value(&xm, tan, s)) / (2.0 * h)
        })
    }

    fn fd_hess(x: &SVector<f64, 12>, tan: usize, s: f64, h: f64) -> SMatrix<f64, 12, 12> {
        let mut m = SMatrix::<f64, 12, 12>::zeros();
        for k in 0..12 {
            let (mut xp, mut xm) = (*x, *x);
            xp[k] += h;
            xm[k] -= h;
            let d = (fold_angle(&xp, tan, s).grad - fold_angle(&xm, tan, s).grad) / (2.0 * h);
            m.set_column(k, &d);
        }
        m
    }

    /// FD step: 1e-5 of the smaller of the coordinate scale and the angular
    /// length scale 1/|∇θ| (θ changes by O(1) over that distance), so nearly
    /// degenerate random configurations (small X² + y²) are not over-stepped.
    fn step(x: &SVector<f64, 12>, tan: usize, s: f64) -> f64 {
        let g = fold_angle(x, tan, s).grad.norm();
        1e-5 * x.amax().min(1.0 / g)
    }

    #[test]
    fn geometric_angle_matches_construction_and_eq5() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let mut n_eq5 = 0;
        for tangent in 0..4 {
            let mut thetas = vec![
                PI,
                PI / 2.0,
                1e-9,
                1e-3,
                PI - 1e-3,
                PI + 1e-3,
                2.0 * PI - 1e-9,
            ];
            for _ in 0..200 {
                thetas.push(rng.range(1e-6, 2.0 * PI - 1e-6));
            }
            for &th in &thetas {
                for stretch in [false, true] {
                    let x = geometric(&mut rng, th, tangent, stretch);
                    let fa = fold_angle(&x, tangent, -1.0);
                    assert!(
                        (fa.theta - th).abs() < 1e-12,
                        "θ={} expected {}",
                        fa.theta,
                        th
                    );
                    assert!((fold_angle_value(&x, tangent, -1.0) - th).abs() < 1e-12);
                    // Flipping s maps θ to 2π − θ.
                    let flipped = fold_angle_value(&x, tangent, 1.0);
                    assert!(
                        (flipped - (2.0 * PI - th)).abs() < 1e-12,
                        "flip {} vs {}",
                        flipped,
                        th
                    );
                    assert!((fold_angle(&x, tangent, 1.0).theta - flipped).abs() < 1e-15);
                    // Eq. 5 agrees on (0, π] where acos is well conditioned
                    // (error ~ ε/sin θ), and reflects θ > π back to 2π − θ.
                    let e5 = fold_angle_eq5(&x);
                    if th > 1e-3 * 0.999 && th < PI - 1e-3 * 0.999 {
                        assert!((e5 - th).abs() < 1e-10, "eq5 {} vs {}", e5, th);
                        n_eq5 += 1;
                    } else if th > PI + 1e-3 * 0.999 && th < 2.0 * PI - 1e-3 * 0.999 {
                        assert!((e5 - (2.0 * PI - th)).abs() < 1e-10);
                    } else if th == PI {
                        // acos(−1 + O(ε)) loses half the digits right at flat.
                        assert!((e5 - PI).abs() < 1e-7, "eq5 at flat {}", e5);
                    }
                }
            }
        }
        assert!(n_eq5 > 500);
    }

    fn check_fd(x: &SVector<f64, 12>, tan: usize, s: f64, what: &str) {
        let fa = fold_angle(x, tan, s);
        assert!(fa.theta.is_finite(), "{what}: θ not finite");
        assert!(
            fa.grad.iter().all(|v| v.is_finite()),
            "{what}: grad not finite"
        );
        assert!(
            fa.hess.iter().all(|v| v.is_finite()),
            "{what}: hess not finite"
        );
        let h = step(x, tan, s);
        let g = fd_grad(x, tan, s, h);
        let eg = (g - fa.grad).norm() / fa.grad.norm();
        assert!(eg < 1e-6, "{what}: grad rel err {eg:e} (θ={})", fa.theta);
        let hf = fd_hess(x, tan, s, h);
        let eh = (hf - fa.hess).norm() / fa.hess.norm();
        assert!(eh < 1e-6, "{what}: hess rel err {eh:e} (θ={})", fa.theta);
        let asym = (fa.hess - fa.hess.transpose()).norm() / fa.hess.norm();
        assert!(asym < 1e-14, "{what}: hess asymmetry {asym:e}");
    }

    #[test]
    fn finite_differences_random_and_geometric_including_singular_points() {
        let mut rng = Rng(0xD1B5_4A32_D192_ED03);
        for tan in 0..4 {
            for s in [1.0, -1.0] {
                // Independent random vectors: t generally not in the facet planes.
                for _ in 0..40 {
                    let x = random_x(&mut rng);
                    check_fd(&x, tan, s, "random");
                }
                // Geometric, stretched/sheared, whole range.
                for _ in 0..40 {
                    let th = rng.range(1e-3, 2.0 * PI - 1e-3);
                    let x = geometric(&mut rng, th, tan, true);
                    check_fd(&x, tan, s, "geometric");
                }
                // Within 1e-6 rad of π (flat, Eq. 7 singular), of 0 and of
                // 2π from below (Eq. 5/7 singular, atan2 branch cut).
                let special = [
                    PI,
                    PI + 1e-7,
                    PI - 1e-7,
                    PI + 9e-7,
                    PI - 9e-7,
                    1e-7,
                    5e-7,
                    9e-7,
                    2.0 * PI - 1e-7,
                    2.0 * PI - 5e-7,
                    2.0 * PI - 9e-7,
                ];
                for &th in &special {
                    for stretch in [false, true] {
                        let x = geometric(&mut rng, th, tan, stretch);
                        let t = fold_angle(&x, tan, -1.0).theta;
                        assert!((t - th).abs() < 1e-12);
                        check_fd(&x, tan, s, "near-singular");
                    }
                }
            }
        }
    }

    #[test]
    fn gradient_only_evaluation_equals_the_full_one() {
        let mut rng = Rng(0x0BAD_5EED_1234_5678);
        for tan in 0..4 {
            for s in [1.0, -1.0] {
                for k in 0..60 {
                    let x = if k % 2 == 0 {
                        random_x(&mut rng)
                    } else {
                        let th = rng.range(1e-3, 2.0 * PI - 1e-3);
                        geometric(&mut rng, th, tan, true)
                    };
                    let full = fold_angle(&x, tan, s);
                    let (th, g) = fold_angle_gradient(&x, tan, s);
                    assert_eq!(th, full.theta);
                    let e = (g - full.grad).norm() / full.grad.norm().max(1e-300);
                    assert!(e < 1e-12, "gradient differs by {e:e}");
                    let mut q = SVector::<f64, 12>::zeros();
                    spring_force(&x, tan, s, |t| 2.0 * t, &mut q);
                    assert!((q - full.grad * (2.0 * full.theta)).norm() <= 1e-12 * q.norm());
                }
            }
        }
    }

    #[test]
    fn invariance_rotation_and_scaling() {
        let mut rng = Rng(0x1234_5678_9ABC_DEF1);
        for tan in 0..4 {
            for case in 0..60 {
                let x = if case % 2 == 0 {
                    random_x(&mut rng)
                } else {
                    let th = rng.range(1e-3, 2.0 * PI - 1e-3);
                    geometric(&mut rng, th, tan, true)
                };
                let s = rng.sign();
                let fa = fold_angle(&x, tan, s);
                // Rigid rotation: θ unchanged, gradient rotates with the vectors.
                let rot = rng.rotation();
                let mut xr = x;
                for b in 0..4 {
                    let v = rot * blk(&x, b);
                    set(&mut xr, b, &v);
                }
                let fr = fold_angle(&xr, tan, s);
                assert!(wrap(fr.theta - fa.theta).abs() < 1e-12);
                for b in 0..4 {
                    let e = (blk(&fr.grad, b) - rot * blk(&fa.grad, b)).norm();
                    assert!(e < 1e-12 * fa.grad.norm());
                }
                for b in 0..4 {
                    // Positive scaling of any one vector: θ unchanged.
                    let c = rng.range(0.2, 5.0);
                    let mut xs = x;
                    let v = blk(&x, b) * c;
                    set(&mut xs, b, &v);
                    assert!(wrap(fold_angle_value(&xs, tan, s) - fa.theta).abs() < 1e-12);
                    // Hence ∂θ/∂v · v = 0 (degree-0 homogeneity) ...
                    let vb = blk(&x, b);
                    let gb = blk(&fa.grad, b);
                    assert!(
                        gb.dot(&vb).abs() < 1e-12 * fa.grad.norm() * x.norm(),
                        "grad·v"
                    );
                    // ... and its derivative: H[:, b]·v_b + e_b ∂θ/∂v_b = 0.
                    let mut r = fa.hess.fixed_columns::<3>(3 * b) * vb;
                    {
                        let mut rb = r.fixed_rows_mut::<3>(3 * b);
                        rb += gb;
                    }
                    assert!(r.norm() < 1e-11 * (fa.hess.norm() * x.norm() + fa.grad.norm()));
                }
            }
        }
    }

    #[test]
    fn spring_force_and_stiffness_match_energy_fd() {
        let mut rng = Rng(0xCAFE_F00D_BEEF_0001);
        for tan in 0..4 {
            for case in 0..30 {
                let s = rng.sign();
                let x = if case % 3 == 0 {
                    random_x(&mut rng)
                } else {
                    // Stay off the branch cut so V(θ(x)) is smooth for FD.
                    let th = rng.range(0.1, 2.0 * PI - 0.1);
                    let th = if s > 0.0 { 2.0 * PI - th } else { th };
                    geometric(&mut rng, th, tan, true)
                };
                let kk = rng.range(0.1, 10.0);
                let th0 = rng.range(0.2, PI);
                let energy = |x: &SVector<f64, 12>| {
                    let d = fold_angle_value(x, tan, s) - th0;
                    0.5 * kk * d * d
                };
                let force = |x: &SVector<f64, 12>| {
                    let th = fold_angle_value(x, tan, s);
                    let (mut q, mut k) =
                        (SVector::<f64, 12>::zeros(), SMatrix::<f64, 12, 12>::zeros());
                    let t2 = spring_force_tangent(x, tan, s, kk * (th - th0), kk, &mut q, &mut k);
                    assert_eq!(t2, th);
                    (q, k)
                };
                let th = fold_angle_value(&x, tan, s);
                if !(0.05..=2.0 * PI - 0.05).contains(&th) {
                    continue; // random config landed next to the cut
                }
                let (q, k) = force(&x);
                let h = step(&x, tan, s);
                let mut qf = SVector::<f64, 12>::zeros();
                let mut kf = SMatrix::<f64, 12, 12>::zeros();
                for i in 0..12 {
                    let (mut xp, mut xm) = (x, x);
                    xp[i] += h;
                    xm[i] -= h;
                    qf[i] = (energy(&xp) - energy(&xm)) / (2.0 * h);
                    kf.set_column(i, &((force(&xp).0 - force(&xm).0) / (2.0 * h)));
                }
                let eq = (qf - q).norm() / q.norm();
                let ek = (kf - k).norm() / k.norm();
                assert!(eq < 1e-6, "q rel err {eq:e}");
                assert!(ek < 1e-6, "k rel err {ek:e}");
            }
        }
    }
}
