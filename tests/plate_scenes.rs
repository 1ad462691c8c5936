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
    assert_eq!(sc.dynamics.options(), falling_plate::adaptive_options());
    assert_eq!(sc.size(), falling_plate::SIDE);
}
