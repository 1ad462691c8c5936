//! Flexible models: form-finding, displacement-controlled path following against load control.

use membrane::crease::CreaseLaw;
use membrane::flexible::FlexibleModel;
use membrane::simulation::Model;
use membrane::verify::zfold;

/// The Miura-ori scene (its grading) with the flexible model on n × n elements per facet.
fn flexible_miura(n: u32) -> membrane::Scene {
    let mut sc = membrane::Scene::from_toml_str(include_str!("../fmu/scenes/miura.toml")).unwrap();
    sc.simulation.fidelity = membrane::scene::Fidelity::Flexible;
    sc.mesh.n = n;
    sc
}

#[test]
fn displacement_control_traces_the_load_controlled_path() {
    let sc = zfold::scene(4, 2, 1.0);
    let mut traced = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
    let du = traced.default_du();
    let mut points = Vec::new();
    traced
        .trace_displacement(600.0, f64::INFINITY, du, |m, u, f| {
            points.push((u, f, m.outputs().rho));
        })
        .unwrap();
    assert!(points.len() > 5);
    // The Z-fold has no limit point: the input grows with U.
    for w in points.windows(2) {
        assert!(w[1].1 > w[0].1 && w[1].0 > w[0].0);
    }
    // Every traced point is an equilibrium: load control at the same input finds the same state.
    let (_, f_last, rho_last) = *points.last().unwrap();
    let mut loaded = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
    for k in 1..=4 {
        loaded.step(&[f_last * k as f64 / 4.0], 1.0).unwrap();
    }
    let rho = loaded.outputs().rho;
    println!("traced rho {rho_last:.9} at F {f_last:.4}, load-controlled {rho:.9}");
    assert!((rho - rho_last).abs() < 1e-8, "{rho} vs {rho_last}");
    assert!(loaded.residual_norm() < 1e-6 * f_last);
}

#[test]
fn miura_form_finding_moves_the_rigid_rest_state() {
    let mut sc = flexible_miura(4);
    // Uniform, as measured when written (the default mesh is graded since issue 11; on 4×4 with
    // p = 3 the form-finding residual ends at 2.1e-8).
    sc.mesh.crease_grading = 1.0;
    let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
    let o = m.outputs();
    let (vm, el) = m.von_mises_max(&m.state().q);
    println!(
        "form-finding: {} iterations, residual {:.2e}; theta = {:?} deg; rho = {:.5}; sigma_vm_max = {:.3} MPa in element {el}",
        m.form_finding.iterations,
        m.form_finding.residual,
        o.theta.iter().map(|t| (t.to_degrees() * 1e4).round() / 1e4).collect::<Vec<_>>(),
        o.rho,
        vm / 1e6
    );
    // The rigid rest state has theta = (11.04, 2.68, 11.04, 2.68) deg and rho = 0.0234; the
    // prestressed flexible equilibrium lies between it and the zero-moment angles.
    assert!(m.residual_norm() < 1e-8);
    assert!(o.rho > 0.0234 && o.rho < 0.1);
    assert!(o
        .theta
        .iter()
        .all(|t| t.to_degrees() > 2.0 && t.to_degrees() < 12.0));
    assert!(o.e_strain > 0.0 && vm > 0.0);
}

// The stiff-facet check against the rigid Eq. 37 force law is the hard case `stiff_facets`
// (`tests/hard_cases.rs`).

#[test]
fn mismatched_meshes_along_a_crease_are_refused_with_a_clear_error() {
    use membrane::flexible::layout::Layout;
    use membrane::flexible::plate_problem;
    use membrane::rigid::RigidModel;
    let sc = zfold::scene(4, 4, 1.0);
    let rest = RigidModel::new(&sc, CreaseLaw::default_law())
        .unwrap()
        .rest_coordinate();
    let mut layout = Layout::new(&sc, rest).unwrap();
    layout.facets[1].ny = 3;
    let Err(e) = plate_problem(&sc, &layout, CreaseLaw::default_law()) else {
        panic!("mismatched meshes must be refused");
    };
    let msg = e.to_string();
    println!("{msg}");
    assert!(msg.contains("do not match along the crease"), "{msg}");
}

/// Issue 5 check: the displacement-driven variant (input U, output F1) and the force-driven one
/// trace the same F1–ρ curve. Every displacement-driven point whose force lies on the force-driven
/// path is compared with the force-driven ρ interpolated at that force. Near the snaps of the
/// force-driven path the two can sit on different stable branches at one force (the displacement
/// drive holds states that the force drive jumps over), so there the agreement is looser.
#[test]
fn displacement_and_force_driven_miura_trace_the_same_curve() {
    use membrane::verify::miura;
    let law = CreaseLaw::default_law();
    let mut sc = membrane::Scene::from_toml_str(include_str!("../fmu/scenes/miura.toml")).unwrap();
    sc.mesh.n = 4;
    let force = miura::flexible_path(&sc, &law, 4, 10).unwrap();
    let mut sd =
        membrane::Scene::from_toml_str(include_str!("../fmu/scenes/miura_displacement.toml"))
            .unwrap();
    sd.mesh.n = 4;
    let mut m = FlexibleModel::new(&sd, law).unwrap();
    assert!(m.is_displacement_controlled());
    let n = 26;
    let mut diffs = Vec::new();
    for k in 1..=n {
        let u = 0.26 * k as f64 / n as f64;
        m.step(&[u], 1.0).unwrap();
        let o = m.outputs();
        let f = o.actuator_force[0];
        // The reaction holds the state: the residual at that force is within the tolerance.
        let x = m.state().q.clone();
        assert!(m.residual_ratio(&x, f) <= 1.0, "residual at U = {u}");
        let p = &force.points;
        let Some(i) = p
            .windows(2)
            .position(|w| w[0].input <= f && f <= w[1].input)
        else {
            continue;
        };
        let (a, b) = (&p[i], &p[i + 1]);
        let w = (f - a.input) / (b.input - a.input);
        let rho = a.outputs.rho + w * (b.outputs.rho - a.outputs.rho);
        diffs.push((rho - o.rho).abs());
        println!(
            "U = {u:.4} m: F1 = {f:.5} N, rho = {:.5} (force-driven at this F1: {rho:.5})",
            o.rho
        );
    }
    let close = diffs.iter().filter(|d| **d < 5e-4).count();
    let worst = diffs.iter().fold(0.0f64, |a, b| a.max(*b));
    println!(
        "{} of {n} points compared: {close} agree within 5e-4 in rho, worst |d rho| = {worst:.2e}",
        diffs.len()
    );
    assert!(diffs.len() >= n * 3 / 4, "{}", diffs.len());
    assert!(close * 10 >= diffs.len() * 8, "{close} of {}", diffs.len());
    assert!(worst < 0.01, "{worst}");
}

/// Issue 5 check: a driving force planned from the flexible quasi-static path (4×4, every
/// converged increment) for a linear rise of ρ, replayed through the flexible model, keeps ρ(t)
/// within 0.005 of the straight line.
#[test]
fn planned_force_from_the_flexible_path_gives_a_linear_rise_of_rho() {
    use membrane::plan::Path;
    use membrane::verify::miura;
    let law = CreaseLaw::default_law();
    let mut sc = membrane::Scene::from_toml_str(include_str!("../fmu/scenes/miura.toml")).unwrap();
    sc.mesh.n = 4;
    // Uniform, as measured when written: on the graded default (p = 3) the path rises faster at
    // the start and the same plan replays within 9.5e-3 instead (issue 11 note).
    sc.mesh.crease_grading = 1.0;
    // 200 output steps, as `membrane plan` takes: the solver's increments are sized by its
    // convergence, and the plan interpolates the path between the recorded points.
    let run = miura::flexible_path(&sc, &law, 4, 200).unwrap();
    let path = Path {
        points: run
            .points
            .iter()
            .map(|p| (p.input, p.outputs.rho))
            .collect(),
    };
    let top = run.points.last().unwrap().outputs.rho;
    // The flexible 4×4 path ends below the rigid 0.997 at the full load: plan to 0.95.
    assert!(top > 0.95, "{top}");
    let (rho_end, n) = (0.95, 100);
    let plan = path.plan(rho_end, 10.0, n).unwrap();
    sc.simulation.fidelity = membrane::scene::Fidelity::Flexible;
    let mut m = FlexibleModel::new(&sc, law).unwrap();
    let rho0 = m.outputs().rho;
    let mut worst = 0.0f64;
    for (k, &(_, f)) in plan.iter().enumerate().skip(1) {
        m.step(&[f], 0.1).unwrap();
        let line = rho0 + (rho_end - rho0) * k as f64 / n as f64;
        worst = worst.max((m.outputs().rho - line).abs());
    }
    println!(
        "plan to rho = {rho_end} over 10 s: F1 from {:.4} to {:.4} N; replay worst |rho - line| = {worst:.2e}",
        plan[0].1,
        plan[n].1
    );
    assert!(worst < 0.005, "{worst}");
}

/// Meshes graded towards the creases resolve the facets' bending boundary layer along the crease:
/// the Z-fold's crease angle φ at 0.3 N/mm on a graded 8×4 mesh is closer to a uniform 32×4 mesh
/// than the uniform 8×4 mesh is.
#[test]
fn crease_grading_resolves_the_bending_layer_of_the_zfold() {
    let phi = |nx: u32, p: f64| {
        let mut sc = zfold::scene(nx, 4, 1.0);
        sc.mesh.crease_grading = p;
        let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
        for k in 1..=3 {
            m.step(&[100.0 * k as f64], 1.0).unwrap();
        }
        0.5 * m.outputs().theta[0].to_degrees()
    };
    let (uniform, graded, fine) = (phi(8, 1.0), phi(8, 2.5), phi(32, 1.0));
    println!("phi at 0.3 N/mm: uniform 8x4 {uniform:.3} deg, graded (p = 2.5) 8x4 {graded:.3} deg, uniform 32x4 {fine:.3} deg");
    assert!((graded - fine).abs() < 0.5 * (uniform - fine).abs());
}

/// On a mesh graded along its creases (the Miura-ori unit refines towards the vertex o, where
/// all four creases start) the couples' tributary lengths are the trapezoid weights of the
/// graded nodes: they sum to the crease length and integrate a linear function of the distance
/// from o exactly, Σ L_k s_k = ℓ²/2. Uniform lengths (ℓ/n per couple) would weight the couples
/// near o by their count, not their length, and the crease moment would not converge to its
/// integral.
#[test]
fn graded_crease_couples_carry_their_tributary_length() {
    let mut sc = flexible_miura(6);
    for p in [1.0, 2.0, 3.0] {
        sc.mesh.crease_grading = p;
        let m = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
        let profile = m.crease_profile(&m.state().q);
        let l = 0.05;
        for c in 0..4 {
            let couples: Vec<_> = profile.iter().filter(|s| s.crease == c).collect();
            assert_eq!(couples.len(), 7);
            let total: f64 = couples.iter().map(|s| s.length).sum();
            let first: f64 = couples.iter().map(|s| s.length * s.distance).sum();
            println!("p = {p}, crease {}: sum L = {total:.12} m, sum L s = {first:.12e} m^2 (l^2/2 = {:.12e})", c + 1, l * l / 2.0);
            assert!((total - l).abs() < 1e-12, "{total}");
            assert!((first - l * l / 2.0).abs() < 1e-12, "{first}");
            let nearest = couples
                .iter()
                .map(|s| s.distance)
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-12, "the profile starts at o: {nearest}");
        }
    }
}

/// The Z-fold against its one-dimensional reference (`membrane::verify::zfold_strip`): away from
/// the crease's ends a 50 mm wide facet bends cylindrically (plane strain), so the plate's fold
/// angle in the middle of the crease is the strip's; towards the free ends the plate bends
/// anticlastically and is softer, as a plane-stress strip (D = Eh³/12) would be. At 1.46 N/mm on
/// 16×20 elements graded towards the crease (p = 2.5): the mid-crease φ within 0.3° of the
/// plane-strain strip's 49.10° (measured: 49.108°; 16×10 gives 50.04° there, 16×30 49.23°), the
/// ends below it (40.7°), and the crease mean (48.88°) between the plane-stress strip's 47.29° and
/// the plane-strain one.
#[test]
fn zfold_mid_crease_matches_the_plane_strain_strip() {
    use membrane::verify::zfold_strip::Strip;
    let law = CreaseLaw::default_law();
    let mut sc = zfold::scene(16, 20, 1.0);
    sc.mesh.crease_grading = 2.5;
    let mut m = FlexibleModel::new(&sc, law.clone()).unwrap();
    for k in 1..=10 {
        m.step(&[146.0 * k as f64], 1.0).unwrap();
    }
    let profile = m.crease_profile(&m.state().q);
    let phi: Vec<(f64, f64)> = profile
        .iter()
        .map(|s| (s.distance, 0.5 * s.theta.to_degrees()))
        .collect();
    let mid = phi
        .iter()
        .min_by(|a, b| (a.0 - 0.025).abs().total_cmp(&(b.0 - 0.025).abs()))
        .unwrap()
        .1;
    let ends = [phi[0].1, phi[phi.len() - 1].1];
    let mean = 0.5 * m.outputs().theta[0].to_degrees();
    let strip = |nu: f64| {
        Strip {
            length: 0.025,
            young: 4.8e9,
            nu,
            h: 100e-6,
            extensible: true,
        }
        .solve_long(&law, 1460.0)
        .unwrap()
        .phi
        .to_degrees()
    };
    let (plane_strain, plane_stress) = (strip(0.3), strip(0.0));
    println!(
        "phi along the crease [deg]: {:?}",
        phi.iter()
            .map(|p| format!("{:.1} mm: {:.3}", 1e3 * p.0, p.1))
            .collect::<Vec<_>>()
    );
    println!("mid {mid:.3}, ends {:.3} / {:.3}, mean {mean:.3}; strip plane strain {plane_strain:.3}, plane stress {plane_stress:.3}", ends[0], ends[1]);
    assert!((mid - plane_strain).abs() < 0.3, "{mid} vs {plane_strain}");
    assert!(ends.iter().all(|e| *e < mid));
    assert!(mean > plane_stress && mean < plane_strain);
}

/// The cheap outputs of a step (what the FMU computes after each step) are the full outputs
/// without the element sums: every other field bit for bit, E_strain and σ_vm,max left out
/// (NaN, `partial`), computed by the FMU on their first read.
#[test]
fn cheap_outputs_are_the_outputs_without_the_element_sums() {
    let sc = flexible_miura(2);
    let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
    m.step(&[3.0], 1.0).unwrap();
    let (full, cheap) = (m.outputs(), m.cheap_outputs());
    assert!(!full.partial && cheap.partial);
    assert!(cheap.e_strain.is_nan() && cheap.sigma_vm_max.is_nan());
    assert!(full.e_strain > 0.0 && full.sigma_vm_max > 0.0);
    let mut same = cheap.clone();
    same.e_strain = full.e_strain;
    same.sigma_vm_max = full.sigma_vm_max;
    same.partial = false;
    assert_eq!(same, full);
    assert!(cheap.state_outputs_finite());
}

/// A controller's steps (1 ms, F1 rising by 1 mN a step from 0.5 N) start from the cubic
/// through the last path points (`PathParameters::uniform_order`) and converge with the kept
/// factor: about one tangent in three steps (the first steps before the points are evenly
/// spaced, and the certifications of stability every `stale_motion`). From the tangent
/// predictor the kept factor now serves too (it is judged by its corrections,
/// `MinimizeOptions::contraction`; before that the tangent predictor took a tangent a step),
/// at about 2.6 times the residuals. Both land on the same equilibria, also when the input
/// turns back.
#[test]
fn a_controllers_steps_extrapolate_the_path_and_keep_the_factor() {
    let sc = flexible_miura(4);
    let run = |uniform_order: usize| {
        let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
        m.path.uniform_order = uniform_order;
        for k in 1..=10 {
            m.step(&[0.05 * k as f64], 0.05).unwrap();
        }
        let before = m.counters();
        let mut rho = Vec::new();
        for k in 1..=30 {
            m.step(&[0.5 + 1e-3 * k as f64], 1e-3).unwrap();
            rho.push(m.outputs().rho);
        }
        let c = m.counters();
        // And back by ten steps: a path that turns repeats its loads, which the extrapolation
        // must not take as points (distinct loads are needed).
        for k in (20..30).rev() {
            m.step(&[0.5 + 1e-3 * k as f64], 1e-3).unwrap();
            rho.push(m.outputs().rho);
        }
        (
            c.tangents - before.tangents,
            c.residuals - before.residuals,
            rho,
            m.state().q.clone(),
        )
    };
    let (t3, r3, rho3, q3) = run(3);
    let (t0, r0, rho0, q0) = run(0);
    println!("30 steps: {t3} tangents, {r3} residuals extrapolated; {t0}, {r0} with the tangent predictor");
    // Measured: 10 tangents and 107 residuals against 10 and 280.
    assert!(
        t3 <= 12 && t3 <= t0,
        "{t3} tangents in 30 steps against {t0}"
    );
    assert!(2 * r3 < r0, "{r3} residuals in 30 steps against {r0}");
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (drho, dq) = (max_diff(&rho3, &rho0), max_diff(&q3, &q0));
    println!("max |drho| {drho:e}, max |dq| {dq:e} m");
    assert!(drho < 1e-8 && dq < 1e-7, "{drho:e} {dq:e}");
}

/// A restored state replays its next step bit for bit, in the same instance and in a new one,
/// also where that step needs shifted tangents: the shift search starts where the state says
/// (its memory is part of the state), not where the instance's earlier steps left it.
#[test]
fn a_restored_quasi_static_step_replays_bit_for_bit() {
    let sc = flexible_miura(4);
    let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
    let full = sc.actuators[0].full_load;
    let mut shifted_steps = 0;
    let bits = |q: &[f64]| q.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    for k in 1..=20 {
        let f = full * k as f64 / 20.0;
        let before = m.state().clone();
        let c0 = m.counters();
        m.step(&[f], 1.0).unwrap();
        let c = m.counters().since(&c0);
        if c.factorizations > c.tangents {
            shifted_steps += 1;
        }
        let first = bits(&m.state().q);
        // A new instance restored from the state's bytes (an FMU state moved between instances).
        let mut fresh = FlexibleModel::new(&sc, CreaseLaw::default_law()).unwrap();
        let saved = membrane::simulation::State::from_bytes(&before.to_bytes()).unwrap();
        fresh.set_state(saved).unwrap();
        fresh.step(&[f], 1.0).unwrap();
        assert!(
            bits(&fresh.state().q) == first,
            "step {k} (F1 = {f} N) differs in a new instance"
        );
        // The same instance, after the step it undoes.
        let after = m.state().clone();
        m.set_state(before).unwrap();
        m.step(&[f], 1.0).unwrap();
        assert!(
            bits(&m.state().q) == first,
            "step {k} (F1 = {f} N) differs on replay"
        );
        assert_eq!(m.state().hist, after.hist);
    }
    println!("{shifted_steps} of 20 steps needed shifted tangents");
    assert!(shifted_steps > 0);
}
