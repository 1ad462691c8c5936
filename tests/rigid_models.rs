//! The rigid-panel models against the paper's closed forms (§3.1, §4.1, §4.2.1) and against
//! energy conservation.

mod common;
use common::root;
use membrane::crease::CreaseLaw;
use membrane::rigid::jet::Jet;
use membrane::rigid::{MiuraUnit, RigidModel};
use membrane::scene::Mode;
use membrane::simulation::{Model, StepError};
use membrane::Scene;

fn scene(name: &str) -> Scene {
    Scene::from_file(&root().join("fmu/scenes").join(name)).unwrap()
}

fn law() -> CreaseLaw {
    CreaseLaw::from_csv_file(&root().join("fmu/scenes/crease_law.csv")).unwrap()
}

fn miura(mode: Mode) -> RigidModel {
    let mut s = scene("miura.toml");
    s.simulation.mode = mode;
    RigidModel::new(&s, law()).unwrap()
}

/// γ1, γ2 from θ1 by Eq. 19–20.
fn gammas(theta1: f64, g0: f64) -> (f64, f64) {
    let g2 = ((theta1 / 2.0).sin() * g0.sin()).asin();
    let g1 = (-g0.cos() / g2.cos()).acos();
    (g1, g2)
}

#[test]
fn rest_state_is_the_eq28_equilibrium() {
    let m = miura(Mode::Quasistatic);
    let o = m.outputs();
    let (t1, t2) = (o.theta[0], o.theta[1]);
    println!(
        "rest: theta1 = {:.5} deg, theta2 = {:.5} deg",
        t1.to_degrees(),
        t2.to_degrees()
    );
    assert!((t1.to_degrees() - 11.0403).abs() < 1e-3);
    assert!((t2.to_degrees() - 2.6787).abs() < 1e-3);
    assert!((o.theta[2] - t1).abs() < 1e-12 && (o.theta[3] - t2).abs() < 1e-12);
    // Eq. 28 with θ0 = 9.4°.
    let th0 = 9.4_f64.to_radians();
    let (g1, g2) = gammas(t1, 104_f64.to_radians());
    let r = (t1 - th0) * g2.cos().powi(2) * t2.sin() + (t2 - th0) * g1.cos().powi(2) * t1.sin();
    assert!(r.abs() < 1e-10, "Eq. 28 residual {r}");
}

#[test]
fn kinematics_agree_with_eq19_to_eq24() {
    let mech = MiuraUnit::new(0.05, 104_f64.to_radians());
    let g0 = mech.gamma0;
    use membrane::rigid::mechanism::{projected_area, Mechanism};
    for i in 1..400 {
        let th1 = std::f64::consts::PI * i as f64 / 400.0;
        let pose = mech.pose(Jet::variable(th1));
        let (g1, _) = gammas(th1, g0);
        let cos_t2 = (g0.cos().powi(2) - (2.0 * g1).cos()) / g0.sin().powi(2);
        assert!(
            (pose.crease_angles[0].v - th1).abs() < 1e-12,
            "θ1 from normals"
        );
        assert!(
            (pose.crease_angles[1].v.cos() - cos_t2).abs() < 1e-12,
            "Eq. 24 at {th1}"
        );
        let rho = projected_area(&pose.outline, [0.0, 0.0, 1.0]) / mech.flat_area();
        assert!((rho - g1.cos() * (th1 / 2.0).sin()).abs() < 1e-12);
        // Facets stay rigid: unit crease vectors keep their sector angles.
        for (k, f) in pose.facets.iter().enumerate() {
            let (a, b) = (f.a.value(), f.b.value());
            let dot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (0.05 * 0.05);
            let sector = [g0, std::f64::consts::PI - g0, std::f64::consts::PI - g0, g0][k];
            assert!((dot - sector.cos()).abs() < 1e-12);
        }
        // Derivatives carried by the jets agree with central differences.
        let h = 1e-6;
        let p = mech.pose(Jet::constant(th1 + h));
        let mnus = mech.pose(Jet::constant(th1 - h));
        let fd = (p.crease_angles[1].v - mnus.crease_angles[1].v) / (2.0 * h);
        assert!((pose.crease_angles[1].d - fd).abs() < 1e-6 * (1.0 + fd.abs()));
    }
}

#[test]
fn eq37_force_matches_virtual_work_and_the_paper() {
    let m = miura(Mode::Quasistatic);
    let law = law();
    let mech = MiuraUnit::new(0.05, 104_f64.to_radians());
    for i in 1..60 {
        let th1 = (15.0 + 2.7 * i as f64).to_radians();
        let f = m.sys.equilibrium_load(th1).unwrap();
        let f37 = mech.eq37_force(th1, |t| 0.05 * law.moment_theta(t).0);
        assert!(
            (f - f37).abs() < 1e-9 * f.abs().max(1e-3),
            "{th1}: {f} vs {f37}"
        );
    }
    // §4.2.1: γ1 = 4.14° gives θ1 = 177.93°, θ2 = 171.5°, ρ = 99.7%, F1 = 12.73 N.
    let g0 = 104_f64.to_radians();
    let g1 = 4.14_f64.to_radians();
    let g2 = (-g0.cos() / g1.cos()).acos();
    let th1 = 2.0 * (g2.sin() / g0.sin()).asin();
    let f = m.sys.equilibrium_load(th1).unwrap();
    println!(
        "gamma1 = 4.14 deg: theta1 = {:.4} deg, F1 = {f:.4} N",
        th1.to_degrees()
    );
    assert!((th1.to_degrees() - 177.93).abs() < 0.005);
    assert!((12.72..=12.735).contains(&f), "F1 = {f}");
}

#[test]
fn quasistatic_ramp_reaches_the_paper_states() {
    let mut m = miura(Mode::Quasistatic);
    let n = 200;
    let mut rho_at = Vec::new();
    let t4 = (52_f64).to_radians().tan();
    let (mut bound, mut u_prev) = (0.0, 0.0);
    for k in 1..=n {
        let f = 12.72 * k as f64 / n as f64;
        m.step(&[f], 0.05).unwrap();
        let o = m.outputs();
        let u = 2.0 * o.actuator_disp[0] + 2.0 * t4 * o.actuator_disp[1];
        bound += 12.72 / n as f64 * (u - u_prev);
        u_prev = u;
        if k == 20 || k == 30 {
            rho_at.push(m.outputs().rho);
        }
    }
    // Load factors 0.10 and 0.15 of 12.72 N (the issue quotes 0.62 and 0.87 at 12.69 N).
    let th1 = m.outputs().theta[0].to_degrees();
    println!("rho at 0.10, 0.15: {rho_at:?}; theta1 at 12.72 N: {th1:.4} deg");
    assert!((rho_at[0] - 0.62).abs() < 0.01 && (rho_at[1] - 0.87).abs() < 0.01);
    assert!((th1 - 177.93).abs() < 0.02);
    // The staircase loss of a step on a stable path lies between 0 and ΔF·ΔU; E_kinetic is zero.
    let o = m.outputs();
    println!(
        "quasi-static: W_ext = {:.6e} J, E_dissipated = {:.6e} J (bound {bound:.6e})",
        o.w_ext, o.e_dissipated
    );
    assert!(o.e_kinetic == 0.0 && o.e_dissipated >= 0.0 && o.e_dissipated <= bound);
}

fn energy_balance(m: &RigidModel, e0: f64) -> f64 {
    let o = m.outputs();
    (o.w_ext - (o.e_crease - e0 + o.e_kinetic + o.e_dissipated)).abs() / o.w_ext.abs()
}

#[test]
fn dynamic_energy_balance_with_work_from_corner_positions() {
    let mut m = miura(Mode::Dynamic);
    let e0 = m.outputs().e_crease;
    let t4 = (52_f64).to_radians().tan();
    let (mut w, mut u_prev) = (0.0, 0.0);
    let n = 2000;
    for k in 1..=n {
        let f = 12.69 * k as f64 / n as f64;
        m.step(&[f], 1e-3).unwrap();
        let o = m.outputs();
        let u = 2.0 * o.actuator_disp[0] + 2.0 * t4 * o.actuator_disp[1];
        w += f * (u - u_prev);
        u_prev = u;
    }
    let o = m.outputs();
    let err = energy_balance(&m, e0);
    println!(
        "dynamic: W = {w:.9e} J, W_ext = {:.9e}, balance error {err:.2e}",
        o.w_ext
    );
    assert!((w - o.w_ext).abs() < 1e-9 * w.abs());
    assert!(err < 1e-6, "energy balance error {err}");
    assert!(o.e_kinetic > 0.0);
}

/// Input derivatives in dynamic mode: one 10 ms step with the load ramped over it is the load
/// ramped continuously (100 held substeps of 0.1 ms at their mid values agree to 1e-6 of the
/// deployment), its work ∫F dU closes the energy balance, and it ends with the input at the end
/// of the ramp. Holding the step's mid value instead (what the model did before) misses the
/// unit's 50–100 Hz mode by orders of magnitude more.
#[test]
fn a_ramped_dynamic_step_follows_the_ramp_inside_the_step() {
    let (h, n, fine) = (1e-2, 50, 100);
    let slope = 0.5; // N/s
    let mut ramped = miura(Mode::Dynamic);
    let mut substeps = miura(Mode::Dynamic);
    let mut mid = miura(Mode::Dynamic);
    let e0 = ramped.outputs().e_crease;
    let (mut worst, mut worst_mid) = (0.0_f64, 0.0_f64);
    for k in 0..n {
        let f = slope * h * k as f64;
        ramped.step_ramp(&[f], &[slope], h).unwrap();
        for j in 0..fine {
            let fj = f + slope * h * (j as f64 + 0.5) / fine as f64;
            substeps.step(&[fj], h / fine as f64).unwrap();
        }
        mid.step(&[f + 0.5 * slope * h], h).unwrap();
        let rho = substeps.outputs().rho;
        worst = worst.max((ramped.outputs().rho - rho).abs());
        worst_mid = worst_mid.max((mid.outputs().rho - rho).abs());
    }
    let err = energy_balance(&ramped, e0);
    println!(
        "ramped steps against 0.1 ms substeps: {worst:.2e} in rho (mid-step value held: {worst_mid:.2e}); energy balance error {err:.2e}"
    );
    assert!(worst < 1e-6 && worst_mid > 100.0 * worst);
    assert!(err < 1e-6, "energy balance error {err}");
    assert!((ramped.outputs().actuator_force[0] - slope * h * n as f64).abs() < 1e-12);
    assert!((ramped.state().time - h * n as f64).abs() < 1e-12);
}

/// A ramp that stops pressing the panels into the folded-flat stop releases them inside the step.
#[test]
fn a_ramped_load_releases_the_folded_flat_stop_inside_the_step() {
    let mut m = miura(Mode::Dynamic);
    let e0 = m.outputs().e_crease;
    for _ in 0..400 {
        m.step(&[-5.0], 1e-3).unwrap();
    }
    let (q_stop, _) = m.sys.mech.q_range();
    println!("after -5 N: q = {:e} rad", m.state().q[0]);
    assert_eq!(m.state().q[0], q_stop, "the stop was not reached");
    m.step(&[-5.0], 0.1).unwrap();
    assert_eq!(m.state().q[0], q_stop, "a held load left the stop");
    // A second unit in the same state, for the reference below.
    let mut r = miura(Mode::Dynamic);
    for _ in 0..400 {
        r.step(&[-5.0], 1e-3).unwrap();
    }
    r.step(&[-5.0], 0.1).unwrap();
    assert_eq!(r.state(), m.state());
    // -5 N up to 0 N over 0.1 s: the load stops pressing at 95% of the step (F = R/U' =
    // -0.26 N), so that its mid-step value (-2.5 N, the old hold) still presses.
    m.step_ramp(&[-5.0], &[50.0], 0.1).unwrap();
    let q = m.state().q[0];
    let err = energy_balance(&m, e0);
    // The reference: 20 000 substeps, each holding the ramp's value at its middle.
    let n = 20_000;
    let dt = 0.1 / n as f64;
    for k in 0..n {
        r.step(&[-5.0 + 50.0 * (k as f64 + 0.5) * dt], dt).unwrap();
    }
    let (qr, wr) = (r.state().q[0], r.outputs().w_ext);
    let w = m.outputs().w_ext;
    println!(
        "after the ramp: q - q_stop = {:.6e} rad (substeps {:.6e}), W_ext {w:.9e} J (substeps {wr:.9e}), balance error {err:.2e}",
        q - q_stop,
        qr - q_stop
    );
    assert!(q - q_stop > 1e-6, "still on the stop: q = {q}");
    assert!((q - qr).abs() < 1e-3 * (qr - q_stop), "q {q} against {qr}");
    assert!(
        (w - wr).abs() < 1e-6 * wr.abs().max(1e-12),
        "W_ext {w} against {wr}"
    );
    assert!(err < 1e-6, "energy balance error {err}");
    // The mid-step hold of the old code does not leave the stop in this step.
    let mut old = miura(Mode::Dynamic);
    for _ in 0..400 {
        old.step(&[-5.0], 1e-3).unwrap();
    }
    old.step(&[-5.0], 0.1).unwrap();
    old.step(&[-2.5], 0.1).unwrap();
    assert_eq!(old.state().q[0], q_stop);
}

#[test]
fn flat_hard_stop_dissipates_and_keeps_the_state_valid() {
    let mut m = miura(Mode::Dynamic);
    let e0 = m.outputs().e_crease;
    let mut hit = false;
    for _ in 0..400 {
        m.step(&[60.0], 1e-3).unwrap();
        let q = m.state().q[0];
        assert!(q <= std::f64::consts::PI && q > 0.0);
        hit |= m.outputs().e_dissipated > 0.0;
    }
    let err = energy_balance(&m, e0);
    println!(
        "flat stop: E_dissipated = {:.6e} J, balance error {err:.2e}",
        m.outputs().e_dissipated
    );
    assert!(hit, "the stop was never reached");
    assert!(err < 1e-6);
}

#[test]
fn limit_point_is_reported_and_the_state_kept() {
    // A softening law: M rises, falls between 20° and 40°, then rises again, so F1(θ1) has a
    // local maximum that load control cannot pass.
    let phi_deg = [0.0, 4.7, 10.0, 20.0, 40.0, 60.0, 90.0];
    let m_vals = [-0.15, 0.0, 0.18, 0.4, 0.1, 0.5, 0.9];
    let law = CreaseLaw::from_samples(
        phi_deg.iter().map(|d: &f64| d.to_radians()).collect(),
        m_vals.to_vec(),
    )
    .unwrap();
    let mut m = RigidModel::new(&scene("miura.toml"), law).unwrap();
    let mut limited = None;
    for k in 1..=400 {
        let f = 20.0 * k as f64 / 400.0;
        let before = m.state().clone();
        match m.step(&[f], 0.01) {
            Ok(()) => {}
            Err(StepError::LimitPoint { limit_input, .. }) => {
                assert_eq!(
                    m.state(),
                    &before,
                    "a failed step must leave the state as it was"
                );
                limited = Some((f, limit_input));
                break;
            }
            Err(e) => panic!("{e}"),
        }
    }
    let (f, fl) = limited.expect("the limit point was not detected");
    println!("limit point at F1 = {fl:.4} N (requested {f:.4} N)");
    assert!(fl < f && fl > f - 20.0 / 400.0 - 1e-9);
}

#[test]
fn zfold_equilibrium_is_moment_balance() {
    let law = law();
    let mut m = RigidModel::new(&scene("zfold.toml"), law.clone()).unwrap();
    let a = 0.025;
    let o = m.outputs();
    assert!(
        (o.theta[0].to_degrees() - 9.4).abs() < 1e-9,
        "{}",
        o.theta[0].to_degrees()
    );
    for q in [20.0, 50.0, 200.0, 1460.0] {
        m.step(&[q], 0.1).unwrap();
        let o = m.outputs();
        let phi = 0.5 * o.theta[0];
        let mphi = law.eval(phi).0;
        assert!(
            (mphi - q * a * phi.cos()).abs() < 1e-10 * mphi.abs(),
            "q = {q}"
        );
        assert!((o.d_e - a * phi.cos()).abs() < 1e-12);
        assert!((o.rho - phi.sin()).abs() < 1e-12);
        println!(
            "q = {q} N/m: phi = {:.4} deg, d_e = {:.4} mm",
            phi.to_degrees(),
            o.d_e * 1e3
        );
    }
}

#[test]
fn planned_force_gives_a_linear_deployment_ratio() {
    let mut m = miura(Mode::Quasistatic);
    let path = membrane::plan::quasi_static_path(&mut m, 12.69, 2000).unwrap();
    let (rho_end, duration, n) = (0.997, 10.0, 500);
    let plan = path.plan(rho_end, duration, n).unwrap();
    let mut replay = miura(Mode::Quasistatic);
    let rho0 = replay.outputs().rho;
    let mut worst: f64 = 0.0;
    for (k, &(_, f)) in plan.iter().enumerate().skip(1) {
        replay.step(&[f], duration / n as f64).unwrap();
        let line = rho0 + (rho_end - rho0) * k as f64 / n as f64;
        worst = worst.max((replay.outputs().rho - line).abs());
    }
    println!(
        "plan: F1 from 0 to {:.4} N; worst |rho - line| = {worst:.2e}",
        plan[n].1
    );
    assert!(worst < 0.005);
    // Beyond the path's reach the planner refuses.
    assert!(path.plan(0.9999, duration, n).is_err());
}
