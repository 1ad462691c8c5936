//! The symmetric half model of the Miura-ori unit (`mesh.half_model`, issue 11): on symmetric
//! states it is the whole unit (residual, tangent, energy, outputs), and its antisymmetric check
//! says exactly when the whole unit's tangent is not positive definite.

mod common;
use common::noise;
use membrane::crease::CreaseLaw;
use membrane::flexible::layout::Layout;
use membrane::flexible::{plate_problem, FlexibleModel};
use membrane::problem::StaticModel;
use membrane::rigid::RigidModel;
use membrane::solve::linear::SparseSolver;
use membrane::solve::newton::{newton_solve, NewtonOptions, NonlinearSystem};
use membrane::{Model, Scene};

/// The shipped unit, flexible, with the mirror image of B's support (D fixed in z as well), so
/// that the whole unit is symmetric: with B alone it carries the loads' moment about y at B.
fn scene(n: u32, p: f64) -> Scene {
    let mut sc = shipped(n, p);
    sc.supports.push(membrane::scene::Support {
        at: "D".into(),
        fix: vec!["z".into()],
    });
    sc
}

fn shipped(n: u32, p: f64) -> Scene {
    let mut sc = Scene::from_toml_str(include_str!("../fmu/scenes/miura.toml")).unwrap();
    sc.simulation.fidelity = membrane::scene::Fidelity::Flexible;
    sc.mesh.n = n;
    sc.mesh.crease_grading = p;
    sc
}

/// The whole unit's and the half model's static models of one scene.
fn models(sc: &Scene) -> (StaticModel, StaticModel) {
    let law = CreaseLaw::default_law();
    let rest = RigidModel::new(sc, law.clone()).unwrap().rest_coordinate();
    let layout = Layout::new(sc, rest).unwrap();
    let mut p = plate_problem(sc, &layout, law).unwrap();
    let full = StaticModel::try_new(&p).unwrap();
    p.mirror = Some(1);
    let half = StaticModel::try_new(&p).unwrap();
    (full, half)
}

/// The whole unit's unknowns of the symmetric state of the half model's unknowns `xh`.
fn expand(full: &StaticModel, half: &StaticModel, xh: &[f64]) -> Vec<f64> {
    let q = half.coordinates(xh);
    full.dofs.dof_slot.iter().map(|&s| q[s]).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Virtual work and the second variation agree: for half directions d, e and their expansions
/// D, E, r_h·d = r(Tx)·D and dᵀK_h e = DᵀK(Tx)E, at a symmetric state off equilibrium (so that
/// every term of the residual counts), with the load on; the energies agree too.
#[test]
fn the_half_model_is_the_whole_unit_on_symmetric_states() {
    let sc = scene(3, 2.0);
    let (mut full, mut half) = models(&sc);
    println!(
        "unknowns: whole unit {}, half model {}, antisymmetric {}",
        full.num_unknowns(),
        half.num_unknowns(),
        half.antisymmetric_unknowns().unwrap()
    );
    assert!(half.num_unknowns() < full.num_unknowns() / 2 + 30);
    let x0 = half.initial_state();
    let xh: Vec<f64> = x0
        .iter()
        .zip(noise(x0.len(), 7))
        .map(|(x, r)| x + 1e-3 * r)
        .collect();
    let xf = expand(&full, &half, &xh);
    let lambda = 2.0;
    let (mut rh, mut rf) = (vec![0.0; xh.len()], vec![0.0; xf.len()]);
    half.residual_and_tangent(&xh, lambda, &mut rh);
    full.residual_and_tangent(&xf, lambda, &mut rf);
    let (kh, kf) = (half.dense_tangent(&xh), full.dense_tangent(&xf));
    let zero = expand(&full, &half, &vec![0.0; xh.len()]);
    for seed in [1, 2, 3] {
        let d = noise(xh.len(), seed);
        let e = noise(xh.len(), seed + 10);
        // The expansion is affine: its linear part maps a direction.
        let lin = |v: &[f64]| -> Vec<f64> {
            expand(&full, &half, v)
                .iter()
                .zip(&zero)
                .map(|(a, b)| a - b)
                .collect()
        };
        let (dd, ee) = (lin(&d), lin(&e));
        let (wh, wf) = (dot(&rh, &d), dot(&rf, &dd));
        println!("virtual work: half {wh:.12e}, whole {wf:.12e}");
        assert!(
            (wh - wf).abs() <= 1e-10 * wf.abs().max(1e-300),
            "{wh} vs {wf}"
        );
        let (vh, vf) = (
            dot(
                &d,
                (&kh * nalgebra::DVector::from_vec(e.clone())).as_slice(),
            ),
            dot(
                &dd,
                (&kf * nalgebra::DVector::from_vec(ee.clone())).as_slice(),
            ),
        );
        println!("second variation: half {vh:.12e}, whole {vf:.12e}");
        assert!((vh - vf).abs() <= 1e-9 * vf.abs(), "{vh} vs {vf}");
    }
    let (eh, ef) = (
        half.strain_energy(&xh) + half.crease_energy(&xh),
        full.strain_energy(&xf) + full.crease_energy(&xf),
    );
    assert!((eh - ef).abs() <= 1e-12 * ef.abs(), "{eh} vs {ef}");
}

/// Along the symmetric branch (the half model's equilibria from 0 to 0.02 N, 4×4, p = 3), the whole unit's
/// tangent is positive definite exactly where both the half model's tangent and the
/// antisymmetric check are: the check sees the loss of stability against breaking the symmetry,
/// and the half model's own tangent stays positive definite past it.
#[test]
fn the_antisymmetric_check_is_the_whole_units_stability() {
    let sc = scene(4, 3.0);
    let (mut full, mut half) = models(&sc);
    let mut solver = SparseSolver::new(&half.pattern).unwrap();
    let opts = NewtonOptions {
        tol_residual: 1e-11,
        max_iterations: 60,
        ..NewtonOptions::default()
    };
    let mut x = half.initial_state();
    let (mut seen_stable, mut seen_unstable) = (false, false);
    for k in 0..=20 {
        // The load is per newton of input.
        let lambda = 0.001 * k as f64;
        newton_solve(&mut half, &mut solver, &mut x, lambda, &opts).unwrap();
        let xf = expand(&full, &half, &x);
        let min_eig = |m: nalgebra::DMatrix<f64>| m.symmetric_eigenvalues().min();
        let (ef, eh) = (
            min_eig(full.dense_tangent(&xf)),
            min_eig(half.dense_tangent(&x)),
        );
        let anti = half.antisymmetric_stable(&x).unwrap();
        if k % 4 == 0 || (ef > 0.0) != (eh > 0.0 && anti) {
            println!(
                "F1 = {:.3} N: whole unit min eigenvalue {ef:.4e}, half {eh:.4e}, antisymmetric stable {anti}",
                0.001 * k as f64
            );
        }
        assert_eq!(ef > 0.0, eh > 0.0 && anti, "at step {k}: {ef} {eh} {anti}");
        seen_stable |= ef > 0.0;
        seen_unstable |= eh > 0.0 && !anti;
    }
    assert!(seen_stable, "the branch starts stable");
    assert!(
        seen_unstable,
        "the branch loses stability against breaking the symmetry"
    );
}

/// The flexible models: the half model's path is the whole unit's while the whole unit stays
/// symmetric (4×4, p = 3), and it reports the input where the antisymmetric check first fails,
/// where the whole unit's θ2 and θ4 separate.
#[test]
fn the_half_model_follows_the_whole_unit_until_the_symmetry_breaks() {
    let law = CreaseLaw::default_law();
    let sc = scene(4, 3.0);
    let mut sh = sc.clone();
    sh.mesh.half_model = true;
    let mut full = FlexibleModel::new(&sc, law.clone()).unwrap();
    let mut half = FlexibleModel::new(&sh, law).unwrap();
    assert!(
        half.build_note().is_none(),
        "symmetric supports: nothing to say"
    );
    let o = (full.outputs(), half.outputs());
    assert!((o.0.rho - o.1.rho).abs() < 1e-12, "{} {}", o.0.rho, o.1.rho);
    let (mut last_symmetric, mut first_split) = (0.0, None);
    for k in 1..=20 {
        let f = 0.001 * k as f64;
        full.step(&[f], 0.1).unwrap();
        half.step(&[f], 0.1).unwrap();
        let (a, b) = (full.outputs(), half.outputs());
        let split = (a.theta[1] - a.theta[3]).abs().to_degrees();
        println!(
            "F1 = {f:.3} N: rho {:.12} / {:.12}, whole unit |theta2 - theta4| {split:.2e} deg, half model {:.1e}",
            a.rho,
            b.rho,
            (b.theta[1] - b.theta[3]).abs().to_degrees()
        );
        assert!((b.theta[1] - b.theta[3]).abs() < 1e-12);
        if split < 1e-9 {
            // Symmetric: the same state.
            assert!(first_split.is_none());
            assert!((a.rho - b.rho).abs() < 1e-9, "{} {}", a.rho, b.rho);
            for (x, y) in a.theta.iter().zip(&b.theta) {
                assert!((x - y).abs() < 1e-9, "{x} {y}");
            }
            assert!((a.e_strain - b.e_strain).abs() <= 1e-6 * a.e_strain);
            last_symmetric = f;
        } else if first_split.is_none() {
            first_split = Some(f);
        }
    }
    let lost = half
        .symmetry_lost
        .expect("the symmetric branch loses stability");
    let split = first_split.expect("the whole unit breaks the symmetry");
    println!(
        "antisymmetric check: stable at {:.5} N, unstable at {lost:.5} N; the whole unit symmetric at {last_symmetric:.3} N, not at {split:.3} N",
        half.symmetric_stable_at
    );
    // The bifurcation lies in both brackets.
    assert!(half.symmetric_stable_at < split && last_symmetric < lost);
    assert!(half.step_work().symmetry_unstable);
    // The symmetric branch is stable again from about 0.33 N (4×4, p = 3), and the whole unit
    // comes back to it: the half model is the whole unit again there.
    let mut back = None;
    for k in 1..=10 {
        let f = 0.02 + 0.05 * k as f64;
        full.step(&[f], 0.1).unwrap();
        half.step(&[f], 0.1).unwrap();
        let (a, b) = (full.outputs(), half.outputs());
        let split = (a.theta[1] - a.theta[3]).abs().to_degrees();
        let unstable = half.step_work().symmetry_unstable;
        println!(
            "F1 = {f:.3} N: rho {:.12} / {:.12}, whole unit |theta2 - theta4| {split:.2e} deg, half model antisymmetric unstable {unstable}",
            a.rho, b.rho
        );
        if !unstable && back.is_none() {
            back = Some(f);
        }
        if back.is_some_and(|b| f > b) {
            assert!(!unstable);
            assert!(split < 1e-9, "{split}");
            // The same equilibrium, to the solver's tolerance (both paths converge to 1e-10
            // of the load scale in the residual, from different iterates).
            assert!((a.rho - b.rho).abs() < 1e-7, "{} {}", a.rho, b.rho);
        }
    }
    assert!(back.is_some_and(|b| b < 0.5), "stable again by 0.5 N");
}

/// With the shipped supports (B alone fixed in z) the half model says that it holds D too.
#[test]
fn the_half_model_says_when_it_mirrors_a_support() {
    let mut sh = shipped(2, 1.0);
    sh.mesh.half_model = true;
    let half = FlexibleModel::new(&sh, CreaseLaw::default_law()).unwrap();
    let note = half.build_note().expect("a note");
    println!("{note}");
    assert!(note.contains("D in z"), "{note}");
}

/// Refusals: the half model of another scene, in dynamics, under displacement control.
#[test]
fn the_half_model_is_refused_where_it_does_not_apply() {
    let law = CreaseLaw::default_law();
    let mut sc = scene(2, 1.0);
    sc.mesh.half_model = true;
    sc.simulation.mode = membrane::scene::Mode::Dynamic;
    let Err(e) = FlexibleModel::new(&sc, law.clone()) else {
        panic!("dynamics must be refused");
    };
    assert!(e.to_string().contains("half_model"), "{e}");
    let mut z = Scene::from_toml_str(include_str!("../fmu/scenes/zfold.toml")).unwrap();
    z.simulation.fidelity = membrane::scene::Fidelity::Flexible;
    z.mesh.half_model = true;
    z.mesh.nx = 4;
    z.mesh.ny = 2;
    let Err(e) = FlexibleModel::new(&z, law) else {
        panic!("the Z-fold has no half model");
    };
    assert!(e.to_string().contains("Miura-ori unit"), "{e}");
}
