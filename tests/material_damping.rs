//! Material (strain-rate) damping of the facets (issue 10): the assembled material stiffness
//! and the matrix-free damping force agree, and the force vanishes on rigid motion.

mod common;
use common::noise;
use membrane::assembly::SparseMatrix;
use membrane::crease::CreaseLaw;
use membrane::flexible::layout::Layout;
use membrane::flexible::plate_problem;
use membrane::problem::StaticModel;
use membrane::rigid::RigidModel;
use membrane::Scene;

fn unit(n: u32) -> StaticModel {
    let mut sc = Scene::from_toml_str(include_str!("../fmu/scenes/miura.toml")).unwrap();
    sc.simulation.fidelity = membrane::scene::Fidelity::Flexible;
    sc.mesh.n = n;
    let law = CreaseLaw::default_law();
    let rest = RigidModel::new(&sc, law.clone()).unwrap().rest_coordinate();
    let layout = Layout::new(&sc, rest).unwrap();
    StaticModel::try_new(&plate_problem(&sc, &layout, law).unwrap()).unwrap()
}

#[test]
fn the_damping_force_is_the_material_stiffness_times_the_velocity() {
    let mut m = unit(2);
    let x0 = m.initial_state();
    let x: Vec<f64> = x0
        .iter()
        .zip(noise(x0.len(), 3))
        .map(|(a, b)| a + 1e-3 * b)
        .collect();
    let v = noise(x.len(), 5);
    let mut km = SparseMatrix::zeros(&m.pattern);
    assert!(m.material_tangent_into(&x, &mut km.values));
    let mut kv = vec![0.0; x.len()];
    km.mul_vec(&m.pattern, &v, &mut kv);
    let mut f = vec![0.0; x.len()];
    assert!(m.material_force_into(&x, &v, &mut f));
    let err = kv
        .iter()
        .zip(&f)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let scale = kv.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    println!("max |K_m v - f_d| {err:.3e} of {scale:.3e}");
    assert!(err <= 1e-10 * scale, "{err} {scale}");
}

/// A free square plate spinning in its plane (ω = 2π rad/s, a quarter turn): the material
/// damping dissipates only what the spin's small centrifugal stretching costs, while the
/// classical β_K K₀ damping of the same β_K resists the rotation itself.
#[test]
fn a_spinning_plate_is_not_damped_by_its_rotation() {
    use membrane::element::PlateMaterial;
    use membrane::mesh::{slot, Facet};
    use membrane::problem::PlateProblem;
    use membrane::solve::dynamics::{DynState, Integrator, IntegratorOptions};
    use nalgebra::Vector3;
    let facet = Facet {
        origin: Vector3::new(-0.025, -0.025, 0.0),
        a: Vector3::new(0.05, 0.0, 0.0),
        b: Vector3::new(0.0, 0.05, 0.0),
        nx: 2,
        ny: 2,
        grading: 1.0,
        refine: [membrane::mesh::facet::Refine::Uniform; 2],
    };
    let mat = PlateMaterial {
        young: 4.8e9,
        poisson: 0.3,
        thickness: 1e-4,
        density: 1420.0,
    };
    let omega = 2.0 * std::f64::consts::PI;
    let mut results = Vec::new();
    for material in [false, true] {
        let mut sys = StaticModel::try_new(&PlateProblem::single(facet.clone(), mat)).unwrap();
        let q0 = sys.initial_state();
        let full = sys.coordinates(&q0);
        // Rigid spin about z: every nodal vector turns, d/dt r = ω ẑ × r.
        let w = Vector3::new(0.0, 0.0, omega);
        let mut v = vec![0.0; q0.len()];
        for (k, &s) in sys.dofs.dof_slot.iter().enumerate() {
            let (node, c) = (s / 9, s % 9);
            let base = slot(node, 3 * (c / 3));
            let r = Vector3::new(full[base], full[base + 1], full[base + 2]);
            v[k] = w.cross(&r)[c % 3];
        }
        let mass = sys.mass_matrix();
        let opts = IntegratorOptions {
            rayleigh_stiffness: 1e-4,
            material_damping: material,
            fixed_step: 1e-3,
            // Newton to 1e-2 of 1e-8 × 50 mm per step: the energy is then the damping's alone.
            tolerance: 1e-8,
            ..IntegratorOptions::default()
        };
        let mut integ = Integrator::new(&mut sys, mass, Vec::new(), 0.05, &q0, opts).unwrap();
        let mut st = DynState {
            q: q0.clone(),
            v,
            ..DynState::default()
        };
        let e0 = integ.kinetic_energy(&st.v);
        integ.advance(&mut sys, &mut st, 0.25, &|_| 0.0).unwrap();
        let e1 = integ.kinetic_energy(&st.v);
        println!(
            "{}: kinetic energy {e0:.6e} -> {e1:.6e} J, E_damping {:.3e} J",
            if material {
                "material damping"
            } else {
                "beta_K K0"
            },
            st.e_damping
        );
        results.push((e0, e1, st.e_damping));
    }
    let (k0, km) = (results[0], results[1]);
    // K₀ damping takes a visible share of the spin's energy; material damping almost none.
    assert!(k0.2 > 1e-3 * k0.0, "{k0:?}");
    assert!(km.2 < 1e-3 * k0.2, "{km:?} vs {k0:?}");
    assert!((km.1 - km.0).abs() < 1e-3 * km.0, "{km:?}");
}
