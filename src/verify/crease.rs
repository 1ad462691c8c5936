//! Finite-difference checks of the crease spring: the signed fold angle's gradient and Hessian
//! (also within 1e-6 rad of flat and of folded-flat), and the assembled Z-fold system (strain +
//! crease energy, its residual and tangent) at a perturbed state.

use super::CaseResult;
use crate::crease::spring::{fold_angle, fold_angle_value};
use crate::crease::CreaseLaw;
use crate::flexible::FlexibleModel;
use crate::solve::newton::NonlinearSystem;
use nalgebra::{DVector, SVector, Vector3};
use std::time::Instant;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec3(&mut self) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next())
    }
}

/// Two facets sharing the crease direction t at fold angle θ, stretched and sheared a little.
fn configuration(rng: &mut Rng, theta: f64) -> SVector<f64, 12> {
    let t = rng.vec3().normalize();
    let u = t.cross(&rng.vec3()).normalize();
    // Facet j's in-plane direction is facet i's rotated by π − θ about t (Rodrigues).
    let rot = |v: Vector3<f64>, a: f64| {
        v * a.cos() + t.cross(&v) * a.sin() + t * t.dot(&v) * (1.0 - a.cos())
    };
    let ui = u;
    let uj = rot(u, std::f64::consts::PI - theta);
    let s = |rng: &mut Rng| 1.0 + 0.2 * rng.next();
    let (p1, p2) = (t * s(rng), ui * s(rng) + t * 0.1 * rng.next());
    let (q1, q2) = (t * s(rng), uj * s(rng) + t * 0.1 * rng.next());
    // Normals n_i = p1 × p2 and n_j = q1 × q2 point the same way in the flat state.
    let mut x = SVector::<f64, 12>::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&p1);
    x.fixed_rows_mut::<3>(3).copy_from(&p2);
    x.fixed_rows_mut::<3>(6).copy_from(&q1);
    x.fixed_rows_mut::<3>(9).copy_from(&q2);
    x
}

/// Worst relative FD error of the gradient and the Hessian of θ over configurations near `theta`.
fn angle_fd(theta: f64, trials: usize) -> (f64, f64) {
    let mut rng = Rng(0x9e3779b97f4a7c15 ^ theta.to_bits());
    let (mut eg, mut eh) = (0.0f64, 0.0f64);
    for _ in 0..trials {
        let x = configuration(&mut rng, theta);
        let s = if fold_angle_value(&x, 0, 1.0) < std::f64::consts::PI {
            1.0
        } else {
            -1.0
        };
        let fa = fold_angle(&x, 0, s);
        let h = 1e-6;
        let mut g = SVector::<f64, 12>::zeros();
        for k in 0..12 {
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            let (a, b) = (fold_angle_value(&xp, 0, s), fold_angle_value(&xm, 0, s));
            // Near folded-flat the value may wrap by 2π across the cut.
            let mut d = a - b;
            d -= (d / (2.0 * std::f64::consts::PI)).round() * 2.0 * std::f64::consts::PI;
            g[k] = d / (2.0 * h);
            let col = (fold_angle(&xp, 0, s).grad - fold_angle(&xm, 0, s).grad) / (2.0 * h);
            eh = eh.max((col - fa.hess.column(k)).norm() / fa.hess.norm().max(1e-300));
        }
        eg = eg.max((g - fa.grad).norm() / fa.grad.norm());
    }
    (eg, eh)
}

/// Fold-angle rows: generic angles, within 1e-6 of π and of 0.
pub fn cases() -> Vec<CaseResult> {
    let mut rows = Vec::new();
    for (name, th) in [
        ("generic 70 deg", 70f64.to_radians()),
        ("flat pi-1e-6", std::f64::consts::PI - 1e-6),
        ("flat pi", std::f64::consts::PI),
        ("folded 1e-6", 1e-6),
    ] {
        let t = Instant::now();
        let (eg, eh) = angle_fd(th, 20);
        let secs = t.elapsed().as_secs_f64();
        rows.push(CaseResult::with_error(
            &format!("crease dtheta/de FD, {name}"),
            0.0,
            eg,
            eg,
            1e-6,
            "12 coords",
            secs,
        ));
        rows.push(CaseResult::with_error(
            &format!("crease d2theta/de2 FD, {name}"),
            0.0,
            eh,
            eh,
            1e-6,
            "12 coords",
            0.0,
        ));
    }
    rows.extend(assembled());
    rows
}

/// The assembled Z-fold (2 × 2 elements per facet) at a perturbed state under load:
/// directional FD of the potential against the residual and of the residual against the tangent.
fn assembled() -> Vec<CaseResult> {
    let t = Instant::now();
    let sc = super::zfold::scene(2, 2, 1.0);
    let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).expect("Z-fold builds");
    let lambda = 300.0;
    let n = m.sys.num_unknowns();
    let mut rng = Rng(42);
    let x0: Vec<f64> = m
        .sys
        .initial_state()
        .iter()
        .map(|v| v + 2e-3 * rng.next())
        .collect();
    let unit = m.sys.load.clone();
    let potential = |m: &FlexibleModel, x: &[f64]| {
        m.sys.strain_energy(x) + m.sys.crease_energy(x)
            - lambda * unit.iter().zip(x).map(|(l, v)| l * v).sum::<f64>()
    };
    let d: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    let h = 1e-7;
    let shift = |s: f64| -> Vec<f64> { x0.iter().zip(&d).map(|(a, b)| a + s * b).collect() };
    let mut r = vec![0.0; n];
    m.sys.residual(&x0, lambda, &mut r);
    let rd: f64 = r.iter().zip(&d).map(|(a, b)| a * b).sum();
    let fd = (potential(&m, &shift(h)) - potential(&m, &shift(-h))) / (2.0 * h);
    let e_grad = (fd - rd).abs() / rd.abs();
    let k = m.sys.dense_tangent(&x0);
    let kd = &k * DVector::from_column_slice(&d);
    let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
    m.sys.residual(&shift(h), lambda, &mut rp);
    m.sys.residual(&shift(-h), lambda, &mut rm);
    let fdk = DVector::from_iterator(n, rp.iter().zip(&rm).map(|(a, b)| (a - b) / (2.0 * h)));
    let e_tan = (fdk - &kd).norm() / kd.norm();
    let secs = t.elapsed().as_secs_f64();
    vec![
        CaseResult::with_error(
            "zfold assembled residual vs FD energy",
            0.0,
            e_grad,
            e_grad,
            1e-6,
            "2x2",
            secs,
        ),
        CaseResult::with_error(
            "zfold assembled tangent vs FD residual",
            0.0,
            e_tan,
            e_tan,
            1e-6,
            "2x2",
            0.0,
        ),
    ]
}
