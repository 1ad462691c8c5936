//! Benchmark scenes written as files (fmu/scenes/benchmarks) reproduce the coded benchmarks: the
//! scene format expresses single facets, edge supports and loads without code.

mod common;
use common::root;
use membrane::mesh::slot;
use membrane::problem::{EdgeSupport, StaticModel};
use membrane::scene::plate::PlateScene;
use membrane::simulation::plate::solve_plate_scene;
use membrane::verify::{kirchhoff, strip};

fn solve(name: &str) -> (StaticModel, Vec<f64>, PlateScene) {
    let sc = PlateScene::from_file(&root().join("fmu/scenes/benchmarks").join(name)).unwrap();
    let (model, x, _) = solve_plate_scene(&sc, |_, _| {}).unwrap();
    (model, x, sc)
}

fn centre_w(model: &StaticModel, x: &[f64], n: usize) -> f64 {
    let c = model
        .mesh
        .global_node(0, model.mesh.facets[0].node(n / 2, n / 2));
    model.coordinates(x)[slot(c, 2)]
}

#[test]
fn sze_strip_scene_gives_the_benchmark_tip_response() {
    let (model, x, _) = solve("sze_strip.toml");
    let tip = model.mesh.facets[0].edge_nodes(1);
    let nodes: Vec<usize> = tip.iter().map(|&n| model.mesh.global_node(0, n)).collect();
    let d = model.mean_displacement(&x, &nodes);
    let coded = strip::run(0.0, 16);
    let &(_, mu, w) = coded.points.last().unwrap();
    println!(
        "scene: -u = {:.6}, w = {:.6}; coded: {mu:.6}, {w:.6}",
        -d.x, d.z
    );
    assert!((-d.x - mu).abs() < 1e-6 * mu && (d.z - w).abs() < 1e-6 * w);
    // Sze et al. (2004) at P_max: (3.286, 6.698), within 1% of the tip displacement.
    let r = (3.286f64.powi(2) + 6.698f64.powi(2)).sqrt();
    assert!(((-d.x - 3.286).powi(2) + (d.z - 6.698).powi(2)).sqrt() < 0.01 * r);
}

#[test]
fn plate_scenes_give_the_kirchhoff_and_morley_deflections() {
    for (file, support, alpha_ref, tol) in [
        (
            "ss_plate.toml",
            Some(EdgeSupport::SimplySupported),
            0.0040624,
            0.005,
        ),
        (
            "clamped_plate.toml",
            Some(EdgeSupport::Clamped),
            0.0012653,
            0.01,
        ),
        ("morley_skew.toml", None, 4.08e-4, 0.02),
    ] {
        let (model, x, sc) = solve(file);
        let m = &sc.material;
        let d = m.young * m.h.powi(3) / (12.0 * (1.0 - m.nu * m.nu));
        let q = sc.loads[0].value[2];
        let n = sc.facets[0].mesh[0] as usize;
        let alpha = centre_w(&model, &x, n) * d / q;
        let err = (alpha - alpha_ref) / alpha_ref;
        println!("{file}: alpha = {alpha:.6e}, error {:+.3}%", 100.0 * err);
        assert!(err.abs() < tol, "{file}: {err}");
        if let Some(s) = support {
            let (coded, _, _) = kirchhoff::centre_alpha(n, s, alpha_ref);
            assert!(
                (alpha - coded).abs() < 1e-4 * coded,
                "{file}: scene {alpha} vs coded {coded}"
            );
        }
    }
}

#[test]
fn plate_scene_errors_name_the_key() {
    let text = std::fs::read_to_string(root().join("fmu/scenes/benchmarks/ss_plate.toml")).unwrap();
    let e =
        PlateScene::from_toml_str(&text.replace("mesh = [16, 16]", "mesh = [0, 16]")).unwrap_err();
    assert_eq!(e.key, "facets[0].mesh[0]", "{e}");
    let e = PlateScene::from_toml_str(&text.replace("nu = 0.3", "nu = 0.6")).unwrap_err();
    assert_eq!(e.key, "material.nu", "{e}");
    let e = PlateScene::from_toml_str(
        &text.replace("kind = \"pressure\"", "kind = \"pressure\"\ncolour = 1"),
    )
    .unwrap_err();
    assert_eq!(e.key, "colour", "{e}");
}

/// The falling plate scene file is the verified benchmark (`membrane verify`): the same problem
/// (Exudyn's bending measure, the pinned corner), gravity and adaptive integrator options.
#[test]
fn falling_plate_scene_is_the_verified_benchmark() {
    use membrane::element::Curvature;
    use membrane::verify::falling_plate;
    let sc =
        PlateScene::from_file(&root().join("fmu/scenes/benchmarks/falling_plate.toml")).unwrap();
    let p = sc.to_problem().unwrap();
    let want = falling_plate::problem(8, Curvature::StretchNormalized);
    assert_eq!(format!("{p:?}"), format!("{want:?}"));
    assert_eq!(sc.dynamics.gravity, [0.0, 0.0, -9.81]);
    assert_eq!(sc.dynamics.options(), falling_plate::scene_options());
    assert_eq!(sc.size(), falling_plate::SIDE);
}

/// The cantilever strip rolled up by a follower end moment (Sze, Liu & Lo 2004): the exact
/// inextensible solution is an arc of curvature λM/EI, a half circle at λ = ½ and a full circle
/// at λ = 1 (tip back at the clamp, strain energy M²L/2EI). Checked: the 1% bounds on
/// every mesh, convergence with the mesh, and the energy balance (strain energy = the moment's
/// work ∫λM dθ_tip, trapezoidal over the steps).
#[test]
fn a_follower_end_moment_rolls_the_strip_into_a_circle() {
    use membrane::solve::newton::NonlinearSystem;
    let path = root().join("fmu/scenes/benchmarks/rollup_strip.toml");
    let base = PlateScene::from_file(&path).unwrap();
    let (l, ei) = (12.0, 1.2e6 * 0.1f64.powi(3) / 12.0);
    let m = 2.0 * std::f64::consts::PI * ei / l;
    let exact_energy = m * m * l / (2.0 * ei);
    let mut errors = Vec::new();
    for n in [8u32, 16, 32] {
        let mut sc = base.clone();
        sc.facets[0].mesh = [n, 1];
        // A twin of the solved model that follows the path to read the tip and its rotation.
        let mut twin = StaticModel::try_new(&sc.to_problem().unwrap()).unwrap();
        let nodes: Vec<usize> = twin.mesh.facets[0]
            .edge_nodes(1)
            .iter()
            .map(|&k| twin.mesh.global_node(0, k))
            .collect();
        let (mut half, mut work, mut last) = (None, 0.0, (0.0, 0.0));
        let (model, x, report) = solve_plate_scene(&sc, |rec, x| {
            twin.accept(x);
            let theta = twin.follower_work(x) / m;
            work += 0.5 * (rec.lambda + last.0) * m * (theta - last.1);
            last = (rec.lambda, theta);
            if (rec.lambda - 0.5).abs() < 1e-12 {
                half = Some(twin.mean_displacement(x, &nodes));
            }
        })
        .unwrap();
        let d = model.mean_displacement(&x, &nodes);
        // Tip = reference (L, ·, 0) + displacement; the clamp is at x = 0, z = 0.
        let gap = ((l + d.x).powi(2) + d.z.powi(2)).sqrt() / l;
        let e = model.strain_energy(&x);
        let h = half.expect("λ = 0.5 is a step");
        // Half circle: the tip at x = 0, |z| = 2L/π.
        let half_gap =
            ((l + h.x).powi(2) + (h.z.abs() - 2.0 * l / std::f64::consts::PI).powi(2)).sqrt() / l;
        println!(
            "{n} x 1: tip {gap:.4e} L from the clamp, half-circle tip {half_gap:.4e} L off, end rotation {:.6} x 2 pi, strain energy {e:.4} J (exact {exact_energy:.4}, {:+.3e}), moment work {work:.4} J, {} steps, {} Newton iterations",
            last.1 / (2.0 * std::f64::consts::PI),
            e / exact_energy - 1.0,
            report.steps.len(),
            report.steps.iter().map(|s| s.iterations).sum::<usize>()
        );
        assert!(
            (work / e - 1.0).abs() < 2e-4,
            "energy balance: work {work} vs {e}"
        );
        assert!(
            gap < 0.01 && half_gap < 0.01,
            "tip {gap} L, half circle {half_gap} L"
        );
        assert!(
            (e / exact_energy - 1.0).abs() < 0.01,
            "{e} vs {exact_energy}"
        );
        errors.push((gap, e / exact_energy - 1.0));
    }
    // Converging with the mesh: successive changes shrink.
    let (d1, d2) = (
        (errors[1].0 - errors[0].0).abs() + (errors[1].1 - errors[0].1).abs(),
        (errors[2].0 - errors[1].0).abs() + (errors[2].1 - errors[1].1).abs(),
    );
    assert!(d2 < 0.5 * d1, "{errors:?}");
}
