//! Sampled fields of a plate-and-crease state, for viewing (the metrics stage): the deformed
//! facets sampled finer than their nodes (the ANCF position field is cubic inside an element, so
//! a facet drawn through its nodes alone looks flatter than it is), with the displacement, the
//! von Mises stress and the membrane strain at every sample point, and the creases as lines
//! through their node couples with the fold angle and the crease moment there.
//!
//! Writers of file formats ([`crate::vtk`]) and renderers read a [`SurfaceField`]; nothing here
//! knows of either.

use crate::element::plate::Vec36;
use crate::problem::StaticModel;
use nalgebra::Vector3;

/// The sampled surface of one state.
#[derive(Clone, Debug, Default)]
pub struct SurfaceField {
    /// Sample points per element edge (1: the element corners only).
    pub subdivisions: usize,
    /// Current positions (m), facet after facet, each facet a grid of
    /// `(nx·s + 1) × (ny·s + 1)` points, row by row.
    pub points: Vec<Vector3<f64>>,
    /// Displacement from the stress-free reference configuration (m).
    pub displacement: Vec<Vector3<f64>>,
    /// Von Mises stress of the mid-surface (Pa).
    pub von_mises_mid: Vec<f64>,
    /// Von Mises stress, the larger of the two faces z = ±h/2 (Pa).
    pub von_mises_faces: Vec<f64>,
    /// Membrane Green–Lagrange strain `[E11, E22, E12]` in the facet's material frame (axis 1
    /// along the facet's first edge, axis 2 normal to it in the facet's plane).
    pub membrane_strain: Vec<[f64; 3]>,
    /// Quadrilaterals (point indices, counter-clockwise in the facet's parameters).
    pub quads: Vec<[usize; 4]>,
    /// The facet of each quadrilateral.
    pub quad_facet: Vec<usize>,
    /// One polyline per crease.
    pub creases: Vec<CreaseLine>,
}

/// A crease as the line through its node couples.
#[derive(Clone, Debug, Default)]
pub struct CreaseLine {
    pub crease: usize,
    /// Current positions of the couples (m), in order along the crease.
    pub points: Vec<Vector3<f64>>,
    /// Bilateral fold angle θ at each couple (rad).
    pub theta: Vec<f64>,
    /// Crease moment per unit length M(θ/2) at each couple (N·m/m).
    pub moment: Vec<f64>,
}

/// Samples the state `x` of `model` with `subdivisions` (≥ 1) sample intervals per element edge.
/// Values at points shared by several elements of a facet are their mean (positions agree there;
/// stress and strain are continuous only inside an element).
pub fn surface(model: &StaticModel, x: &[f64], subdivisions: usize) -> SurfaceField {
    let s = subdivisions.max(1);
    let q = model.coordinates(x);
    let mut out = SurfaceField {
        subdivisions: s,
        ..SurfaceField::default()
    };
    let mut element = 0;
    for (fi, fm) in model.mesh.facets.iter().enumerate() {
        let (nx, ny) = (fm.facet.nx, fm.facet.ny);
        let (gx, gy) = (nx * s + 1, ny * s + 1);
        let base = out.points.len();
        let n = gx * gy;
        let mut pos = vec![Vector3::zeros(); n];
        let mut disp = vec![Vector3::zeros(); n];
        let mut mid = vec![0.0; n];
        let mut faces = vec![0.0; n];
        let mut strain = vec![[0.0; 3]; n];
        let mut count = vec![0u32; n];
        for j in 0..ny {
            for i in 0..nx {
                let el = &model.elements[element];
                let e: Vec36 = model.mesh.gather(&q, &model.element_slots[element]);
                element += 1;
                for b in 0..=s {
                    for a in 0..=s {
                        let (xi, eta) = (a as f64 / s as f64, b as f64 / s as f64);
                        let k = (j * s + b) * gx + i * s + a;
                        let r = el.position(&e, xi, eta);
                        let (eps, vm_mid, vm_faces) = el.strain_and_von_mises_at(&e, xi, eta);
                        pos[k] += r;
                        disp[k] += r - el.position(el.reference(), xi, eta);
                        mid[k] += vm_mid;
                        faces[k] += vm_faces;
                        for c in 0..3 {
                            strain[k][c] += if c == 2 { 0.5 * eps[c] } else { eps[c] };
                        }
                        count[k] += 1;
                    }
                }
            }
        }
        for k in 0..n {
            let w = 1.0 / f64::from(count[k]);
            out.points.push(pos[k] * w);
            out.displacement.push(disp[k] * w);
            out.von_mises_mid.push(mid[k] * w);
            out.von_mises_faces.push(faces[k] * w);
            out.membrane_strain.push(strain[k].map(|v| v * w));
        }
        for j in 0..gy - 1 {
            for i in 0..gx - 1 {
                let p = |i: usize, j: usize| base + j * gx + i;
                out.quads
                    .push([p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]);
                out.quad_facet.push(fi);
            }
        }
    }
    for (k, ((crease, theta, _), c)) in model
        .crease_angles(x)
        .into_iter()
        .zip(model.couples())
        .enumerate()
    {
        let law = model.couple_law(k);
        if out.creases.last().is_none_or(|l| l.crease != crease) {
            out.creases.push(CreaseLine {
                crease,
                ..CreaseLine::default()
            });
        }
        let line = out.creases.last_mut().expect("pushed above");
        let node = model.mesh.global_node(c.node_i.0, c.node_i.1);
        line.points.push(model.node_position(x, node));
        line.theta.push(theta);
        line.moment
            .push(law.map_or(f64::NAN, |l| l.moment_theta_with_contact(theta).0));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crease::CreaseLaw;
    use crate::flexible::FlexibleModel;
    use crate::scene::Scene;
    use crate::simulation::Model;

    fn miura(n: u32) -> FlexibleModel {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fmu/scenes");
        let mut sc = Scene::from_file(&dir.join("miura.toml")).unwrap();
        sc.simulation.fidelity = crate::scene::Fidelity::Flexible;
        sc.mesh.n = n;
        let law = CreaseLaw::from_csv_file(&sc.crease_law_path(&dir)).unwrap();
        FlexibleModel::new(&sc, law).unwrap()
    }

    #[test]
    fn the_sampled_surface_passes_through_the_nodes_and_agrees_with_the_gauss_stress() {
        let m = miura(3);
        let sys = &m.sys;
        let x = &m.state().q;
        let s = 4;
        let f = surface(sys, x, s);
        let per_facet = (3 * s + 1) * (3 * s + 1);
        assert_eq!(f.points.len(), 4 * per_facet);
        assert_eq!(f.quads.len(), 4 * 9 * s * s);
        // Every node is a sample point, at its current position.
        let q = sys.coordinates(x);
        for (fi, fm) in sys.mesh.facets.iter().enumerate() {
            for j in 0..=3 {
                for i in 0..=3 {
                    let node = sys.mesh.global_node(fi, fm.node(i, j));
                    let k = fi * per_facet + (j * s) * (3 * s + 1) + i * s;
                    let r = Vector3::new(
                        q[crate::mesh::slot(node, 0)],
                        q[crate::mesh::slot(node, 1)],
                        q[crate::mesh::slot(node, 2)],
                    );
                    assert!(
                        (f.points[k] - r).norm() < 1e-14,
                        "facet {fi} node ({i},{j})"
                    );
                    let d = r - sys.mesh.reference_position(node);
                    assert!((f.displacement[k] - d).norm() < 1e-14);
                }
            }
        }
        // Inside an element (a point no other element shares) the strain is the element's,
        // with the tensor shear E12 = ½·(2E12).
        let (el, e) = (&sys.elements[0], sys.mesh.gather(&q, &sys.element_slots[0]));
        let k = (3 * s + 1) + 1; // (a, b) = (1, 1) of element 0 of facet 0
        let (eps, _) = el.membrane_strain_and_curvature(&e, 0.25, 0.25);
        let want = [eps[0], eps[1], 0.5 * eps[2]];
        for (got, w) in f.membrane_strain[k].iter().zip(want) {
            assert!(
                (got - w).abs() <= 1e-15 + 1e-12 * w.abs(),
                "{got:e} against {w:e}"
            );
        }
        assert!(
            want.iter().any(|w| w.abs() > 1e-9),
            "a strain to compare: {want:?}"
        );
        assert!((f.points[k] - el.position(&e, 0.25, 0.25)).norm() < 1e-15);
        // The face stress bounds the mid-surface stress, and the largest face stress at the
        // sample points is of the order of the Gauss-point maximum.
        for (m, fc) in f.von_mises_mid.iter().zip(&f.von_mises_faces) {
            assert!(m.is_finite() && *m <= fc + 1e-9 * fc.abs());
        }
        let (gauss_max, _) = m.von_mises_max(x);
        let sampled_max = f.von_mises_faces.iter().cloned().fold(0.0, f64::max);
        assert!(
            sampled_max > 0.5 * gauss_max && sampled_max < 2.0 * gauss_max,
            "sampled {sampled_max:e} Pa against the Gauss maximum {gauss_max:e} Pa"
        );
        // Four creases, each a line through its couples whose length is the crease length, with
        // the crease law's moment at each couple's angle.
        assert_eq!(f.creases.len(), 4);
        for l in &f.creases {
            let len: f64 = l.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            assert!(
                (len - 0.05).abs() < 2e-3,
                "crease {} length {len}",
                l.crease
            );
            for (t, mo) in l.theta.iter().zip(&l.moment) {
                let law = sys.crease_law().unwrap();
                assert_eq!(*mo, law.moment_theta_with_contact(*t).0);
            }
        }
    }
}
