//! Flexible dynamics: the generalized-α integrator's energy behaviour and the dynamic flexible
//! models (replay, communication steps). The falling plate against another implementation of
//! the element is a `membrane verify` case (run by the test command).

use membrane::crease::CreaseLaw;
use membrane::element::Curvature;
use membrane::flexible::FlexibleModel;
use membrane::problem::{EdgeSupport, NodeCoord, PlateProblem, StaticModel};
use membrane::scene::{Fidelity, Mode};
use membrane::simulation::Model;
use membrane::solve::dynamics::{DynState, Integrator, IntegratorOptions};
use membrane::solve::minimize::EnergySystem;
use membrane::verify::{self, falling_plate};
use nalgebra::Vector3;

#[test]
fn gravity_load_is_the_weight_on_the_positions() {
    let p = falling_plate::problem(4, Curvature::default());
    let sys = StaticModel::new(&p);
    let f = sys.gravity_load(Vector3::new(0.0, 0.0, -9.81));
    // Free plate: the position unknowns' z components carry the whole weight, the gradients'
    // loads cancel pairwise only for a full plate; the total over the unknowns and the pinned
    // corner's share is m g.
    let mut free = PlateProblem::single(p.facets[0].clone(), p.material);
    free.fixes.clear();
    let sys_free = StaticModel::new(&free);
    let ff = sys_free.gravity_load(Vector3::new(0.0, 0.0, -9.81));
    let q0 = sys_free.initial_state();
    // Work of gravity on a rigid lift by 1 m in z: ΔU = −m g.
    let mut lift = vec![0.0; q0.len()];
    for n in 0..sys_free.mesh.num_nodes {
        if let Some(i) = sys_free.dofs.slot_dof[9 * n + 2] {
            lift[i] = 1.0;
        }
    }
    let work: f64 = ff.iter().zip(&lift).map(|(a, b)| a * b).sum();
    let mass = 7810.0 * 0.3 * 0.3 * 0.01;
    assert!(
        (work + mass * 9.81).abs() < 1e-10 * mass * 9.81,
        "{work} vs {}",
        -mass * 9.81
    );
    assert!(f.iter().all(|v| v.is_finite()));
}

/// Cantilever (CFFF) plate released from a small bending velocity field.
fn cantilever() -> (StaticModel, Vec<f64>, Vec<f64>) {
    let mut p = PlateProblem::single(
        verify::kirchhoff::unit_square(4),
        verify::kirchhoff::material(),
    );
    p.supports = vec![[
        EdgeSupport::Free,
        EdgeSupport::Free,
        EdgeSupport::Free,
        EdgeSupport::FullyFixed,
    ]];
    p.fixes.push(NodeCoord {
        facet: 0,
        node: 0,
        coord: 0,
    });
    let sys = StaticModel::new(&p);
    let q0 = sys.initial_state();
    let mut v0 = vec![0.0; q0.len()];
    for n in 0..sys.mesh.num_nodes {
        let x = sys.mesh.reference_position(n).x;
        if let Some(i) = sys.dofs.slot_dof[9 * n + 2] {
            v0[i] = 1e-6 * x * x;
        }
        if let Some(i) = sys.dofs.slot_dof[9 * n + 5] {
            v0[i] = 2e-6 * x;
        }
    }
    (sys, q0, v0)
}

fn free_vibration(rho_inf: f64, dt: f64, t_end: f64) -> (f64, f64) {
    let (mut sys, q0, v0) = cantilever();
    let mass = sys.mass_matrix();
    let opts = IntegratorOptions {
        spectral_radius: rho_inf,
        fixed_step: dt,
        tolerance: 1e-8,
        newton_fraction: 1e-4,
        ..IntegratorOptions::default()
    };
    let mut integ = Integrator::new(&mut sys, mass, Vec::new(), 1.0, &q0, opts).unwrap();
    let e0 = integ.kinetic_energy(&v0);
    let mut st = DynState {
        q: q0,
        v: v0,
        ..DynState::default()
    };
    integ.advance(&mut sys, &mut st, t_end, &|_| 0.0).unwrap();
    let e1 = integ.kinetic_energy(&st.v) + sys.internal_energy(&st.q);
    (e0, e0 - e1)
}

#[test]
fn trapezoidal_rule_conserves_the_energy_of_a_small_free_vibration() {
    // ρ∞ = 1 is the trapezoidal rule: exact energy conservation for a linear system, so only
    // the (tiny) nonlinearity of a 1e-6 m vibration and the Newton tolerance remain.
    let (e0, e_num) = free_vibration(1.0, 0.01, 1.0);
    println!(
        "E0 = {e0:.6e} J, E_num = {e_num:.3e} J ({:.2e} of E0)",
        e_num / e0
    );
    assert!(e0 > 0.0);
    assert!(e_num.abs() <= 1e-8 * e0, "E_num {e_num} of E0 {e0}");
    // ρ∞ < 1 dissipates: a positive E_num.
    let (_, e_diss) = free_vibration(0.6, 0.01, 1.0);
    assert!(e_diss > 1e-6 * e0, "rho_inf 0.6 dissipates {e_diss}");
}

#[test]
fn numerical_dissipation_is_small_positive_and_shrinks_like_dt_squared() {
    let run = |dt: f64| {
        falling_plate::run(
            4,
            Curvature::default(),
            IntegratorOptions {
                fixed_step: dt,
                tolerance: 1e-7,
                ..IntegratorOptions::default()
            },
            0.3,
        )
    };
    let (a, b) = (run(2e-3), run(1e-3));
    let (ea, eb) = (a.e_num(), b.e_num());
    println!(
        "E_num = {ea:.4e} J (2 ms), {eb:.4e} J (1 ms), ratio {:.2}; W_ext = {:.4} J",
        ea / eb,
        b.w_ext
    );
    assert!(eb > 0.0 && ea > eb, "dissipative: {ea}, {eb}");
    assert!(eb < 1e-2 * b.w_ext);
    let ratio = ea / eb;
    assert!((3.0..5.5).contains(&ratio), "ratio {ratio}");
}

fn miura(n: u32, tol: f64) -> FlexibleModel {
    let mut sc = membrane::Scene::from_toml_str(include_str!("../fmu/scenes/miura.toml")).unwrap();
    sc.simulation.fidelity = Fidelity::Flexible;
    sc.simulation.mode = Mode::Dynamic;
    sc.mesh.n = n;
    sc.solver.integrator_tolerance = tol;
    FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap()
}

#[test]
fn dynamic_miura_replays_bit_identically_from_a_saved_state() {
    // F1 = 150 N/s · t: 3 N in 20 ms.
    let ramp = |m: &mut FlexibleModel| {
        let t = m.state().time;
        m.step_ramp(&[150.0 * t], &[150.0], 2e-3)
    };
    let mut m = miura(2, 1e-4);
    for _ in 0..5 {
        ramp(&mut m).unwrap();
    }
    let saved = m.state().clone();
    let bytes = saved.to_bytes();
    let mut first = Vec::new();
    for _ in 0..5 {
        ramp(&mut m).unwrap();
        first.push(m.state().clone());
    }
    // A fresh model (no kept factor) restored from the bytes continues bit for bit.
    let mut other = miura(2, 1e-4);
    other
        .set_state(membrane::simulation::State::from_bytes(&bytes).unwrap())
        .unwrap();
    for s in &first {
        ramp(&mut other).unwrap();
        assert_eq!(other.state(), s);
    }
    let o = other.outputs();
    assert!(o.e_kinetic > 0.0 && o.w_ext > 0.0);
    println!(
        "W_ext {:.4e} J, E_kinetic {:.4e} J, E_num {:.3e} J",
        o.w_ext, o.e_kinetic, o.e_num
    );
}

#[test]
fn dynamic_miura_ramps_the_input_inside_a_communication_step() {
    // The slope of the paper's drive (12.69 N in 10 s) from rest on the 2x2 unit over 20 ms,
    // sent as input derivatives: 1 ms and 10 ms communication steps see the same F(t), so ρ at
    // the common points agrees to the integrator's accuracy; held inputs (a staircase at the
    // 10 ms points) are a different load history and differ by more.
    let slope = 1.269;
    let run = |comm: f64, ramp: bool| {
        let mut m = miura(2, 1e-5);
        let mut rho = Vec::new();
        let steps = (0.02 / comm).round() as usize;
        let every = (0.01 / comm).round() as usize;
        for k in 0..steps {
            let f = slope * k as f64 * comm;
            if ramp {
                m.step_ramp(&[f], &[slope], comm).unwrap();
            } else {
                m.step(&[f], comm).unwrap();
            }
            if (k + 1) % every == 0 {
                rho.push(m.outputs().rho);
            }
        }
        rho
    };
    let diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let fine = run(1e-3, true);
    let coarse = run(1e-2, true);
    let held = run(1e-2, false);
    let (d_ramp, d_held) = (diff(&fine, &coarse), diff(&fine, &held));
    println!("rho 1 ms {fine:?}, 10 ms {coarse:?}, held {held:?}: differences {d_ramp:.3e}, {d_held:.3e}");
    assert!(d_ramp < 0.2 * d_held, "{d_ramp} vs {d_held}");
}

/// A sudden F1 = 3 N closes crease 1 of the 2×2 unit to fully folded within 0.4 ms. Without
/// contact its facets passed through each other there (θ → 0 ≡ 360°) and the crease potential
/// jumped (a 4×4 run created 0.33 J against 0.48 J of work before that was refused). With the
/// contact barrier at closing the crease rests on its contact: every couple stays inside
/// (0, 2π), it does enter the contact zone, and the energy balance holds.
#[test]
fn a_sudden_load_closes_a_crease_onto_its_contact() {
    let mut m = miura(2, 1e-4);
    let zone = CreaseLaw::default_law().contact().zone;
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut gap = f64::INFINITY;
    for _ in 0..100 {
        m.step(&[3.0], 1e-4).unwrap();
        let q = m.state().q.clone();
        for (_, lo, hi) in m.crease_angle_stats(&q) {
            gap = gap.min(lo.min(two_pi - hi));
        }
    }
    println!(
        "closest to closing {:.4} deg of a {:.1} deg zone",
        gap.to_degrees(),
        zone.to_degrees()
    );
    assert!(gap > 0.0 && gap < zone, "gap {gap}");
    let o = m.outputs();
    assert!(
        o.theta
            .iter()
            .all(|t| *t > 0.0 && *t < std::f64::consts::PI),
        "{:?}",
        o.theta
    );
    assert!(
        o.e_num.abs() < 1e-2 * o.w_ext,
        "E_num {} of W_ext {}",
        o.e_num,
        o.w_ext
    );
}

/// The stress field behind `membrane run --stress-at`: one sample per element, its maximum is
/// the `sigma_vm_max` output, and the first element of a facet sits at the vertex o.
#[test]
fn stress_field_holds_the_peak_output_and_locates_it() {
    let mut m = miura(2, 1e-4);
    for k in 0..5 {
        m.step_ramp(&[150.0 * k as f64 * 2e-3], &[150.0], 2e-3)
            .unwrap();
    }
    let field = m.stress_field();
    assert_eq!(field.len(), 4 * 2 * 2);
    let peak = field.iter().map(|s| s.sigma_vm).fold(0.0, f64::max);
    assert_eq!(peak, m.outputs().sigma_vm_max);
    for s in field.iter().filter(|s| s.element == 0) {
        assert_eq!(s.nearest.0, "o", "{s:?}");
        assert!(s.nearest.1 < 0.05 / 2.0 * 1.5, "{s:?}");
    }
}

/// The Z-fold 10×5 under its full load applied suddenly (50 ms, damped by the default β_K):
/// with the damping work integrated like W_ext (½(Cv_n + Cv_{n+1})·Δq) the remainder E_num is
/// a small positive numerical dissipation that shrinks with the integrator tolerance (measured
/// +6.8e-3 J and +2.0e-3 J of 3.35 J in one 50 ms step on 2026-12-18, +1.9e-2 J and +2.4e-3 J
/// on 2026-12-23 after that day's changes of the Newton stop; the rule
/// ½h(vᵀCv_n + vᵀCv_{n+1}) made it negative).
#[test]
fn damping_work_quadrature_leaves_a_positive_numerical_dissipation() {
    let run = |tol: f64| {
        let mut sc = verify::zfold::scene(10, 5, 1.0);
        sc.simulation.fidelity = Fidelity::Flexible;
        sc.simulation.mode = Mode::Dynamic;
        sc.solver.integrator_tolerance = tol;
        let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
        m.step(&[sc.actuators[0].full_load], 0.05).unwrap();
        m.outputs()
    };
    let (a, b) = (run(1e-4), run(1e-5));
    println!(
        "E_num {:.3e} J (1e-4), {:.3e} J (1e-5); E_damping {:.4} J, W_ext {:.4} J",
        a.e_num, b.e_num, b.e_damping, b.w_ext
    );
    assert!(a.e_damping > 0.5 * a.w_ext, "the damping carries the work");
    assert!(a.e_num > 0.0 && b.e_num > 0.0, "{} {}", a.e_num, b.e_num);
    assert!(a.e_num < 1e-2 * a.w_ext);
    assert!(b.e_num < 0.5 * a.e_num);
}
