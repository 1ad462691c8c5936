//! Crease patterns as data (issue 14): the FOLD import reproduces the built-in Miura-ori unit,
//! the Miura-ori sheet's rigid and flexible models.

mod common;
use common::root;
use membrane::crease::CreaseLaw;
use membrane::flexible::FlexibleModel;
use membrane::pattern::fold;
use membrane::scene::{Fidelity, Scene};
use membrane::Model;

fn law() -> CreaseLaw {
    CreaseLaw::from_csv_file(&root().join("fmu/scenes/crease_law.csv")).unwrap()
}

/// A crease law CSV with every moment scaled by `k`.
fn scaled_law(text: &str, k: f64) -> String {
    text.lines()
        .map(|l| match l.split_once(',') {
            Some((phi, m)) if m.parse::<f64>().is_ok() => {
                format!("{phi},{}\n", k * m.parse::<f64>().unwrap())
            }
            _ => format!("{l}\n"),
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn fold_file_of_the_unit_is_imported_with_its_triangles_merged() {
    let text = std::fs::read_to_string(root().join("tests/data/miura_unit.fold")).unwrap();
    let (p, report) = fold::import(&text, None, None).unwrap();
    println!("{report:?}");
    assert_eq!((report.faces, report.facets, report.merged), (8, 4, 4));
    assert_eq!((report.mountains, report.valleys), (1, 3));
    assert_eq!(report.metres_per_unit, 1e-3);
    // The file's edges_foldAngle agree with the folded form it carries.
    assert!(report.fold_angle_gap_deg.unwrap() < 1e-9, "{report:?}");
    let c = p.check().unwrap();
    assert_eq!(c.creases.len(), 4);
    // θ1 of the built-in rest state, to the digits the file was written with.
    let theta1 = c.rest_angles[p.creases.iter().position(|k| k.vertices == [0, 1]).unwrap()];
    assert!(
        (theta1 - 1.926_899_305_708_794_6e-1).abs() < 1e-12,
        "{theta1}"
    );
}

#[test]
fn the_unit_from_fold_reproduces_the_built_in_unit() {
    let fold_scene = Scene::from_file(&root().join("tests/data/miura_unit_fold.toml")).unwrap();
    let mut built_in = Scene::from_file(&root().join("fmu/scenes/miura.toml")).unwrap();
    built_in.simulation.fidelity = Fidelity::Flexible;
    built_in.mesh.n = 4;
    built_in.mesh.crease_grading = 1.0;
    let mut a = FlexibleModel::new(&built_in, law()).unwrap();
    let mut b = FlexibleModel::new(&fold_scene, law()).unwrap();
    // The FOLD facets come in another order (merged triangles first): the creases are matched
    // by their rest angles, x1..x4 = the creases from o to A, B, C, D.
    let p = fold_scene.geometry.pattern().unwrap();
    let order: Vec<usize> = [1, 2, 3, 4]
        .iter()
        .map(|&v| p.creases.iter().position(|c| c.vertices == [0, v]).unwrap())
        .collect();
    let compare = |a: &FlexibleModel, b: &FlexibleModel, what: &str| {
        let (x, y) = (a.outputs(), b.outputs());
        println!(
            "{what}: rho {:.15} / {:.15}, theta1 {:.12} / {:.12} deg",
            x.rho,
            y.rho,
            x.theta[0].to_degrees(),
            y.theta[order[0]].to_degrees()
        );
        assert!(rel(y.rho, x.rho) < 1e-9, "{what}: rho");
        assert!(rel(y.d_e, x.d_e) < 1e-9, "{what}: d_e");
        assert!(rel(y.e_strain, x.e_strain) < 1e-8, "{what}: E_strain");
        for (k, &j) in order.iter().enumerate() {
            assert!(rel(y.theta[j], x.theta[k]) < 1e-9, "{what}: theta{}", k + 1);
        }
        assert!(rel(y.actuator_disp[0], x.actuator_disp[0]) < 1e-8 || x.actuator_disp[0] == 0.0);
    };
    compare(&a, &b, "form-found");
    for f in [2.0, 6.345, 12.69] {
        a.step(&[f], 1.0).unwrap();
        b.step(&[f], 1.0).unwrap();
        compare(&a, &b, &format!("F1 = {f} N"));
    }
}

#[test]
fn fold_files_that_cannot_be_modelled_are_refused_naming_the_cause() {
    let text = std::fs::read_to_string(root().join("tests/data/miura_unit.fold")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        fold::import(&w.to_string(), None, None).unwrap_err().0
    };
    let e = with(&|w| w["edges_assignment"][9] = "U".into());
    assert!(e.contains("edge 9 (U)"), "{e}");
    let e = with(&|w| {
        w["file_frames"] = serde_json::json!([]);
        w.as_object_mut().unwrap().remove("edges_foldAngle");
    });
    assert!(e.contains("no folded form and no edges_foldAngle"), "{e}");
    let e = with(&|w| w["frame_unit"] = "unit".into());
    assert!(e.contains("\"unit\""), "{e}");
    // A flat edge turned into a crease leaves two triangles: not parallelograms.
    let e = with(&|w| w["edges_assignment"][0] = "V".into());
    assert!(e.contains("face 0 (3 vertices)"), "{e}");
    // A unit given serves a file in "unit" and may not contradict the file's.
    let e = fold::import(&text, Some("m"), None).unwrap_err().0;
    assert!(e.contains("frame_unit is \"mm\""), "{e}");
    assert!(fold::import(&text, Some("mm"), None).is_ok());
    let mut w = v.clone();
    w["frame_unit"] = "unit".into();
    let (p, r) = fold::import(&w.to_string(), Some("m"), None).unwrap();
    assert_eq!(r.metres_per_unit, 1.0);
    assert!((p.flat[1][0] - 50.0).abs() < 1e-12);
}

#[test]
fn a_pattern_scene_round_trips_through_its_toml_and_fold_export() {
    let sc = Scene::from_file(&root().join("tests/data/miura_unit_fold.toml")).unwrap();
    let text = sc.to_toml_string();
    let again = Scene::from_toml_str(&text).unwrap();
    assert_eq!(again, sc);
    let p = sc.geometry.pattern().unwrap();
    let (q, _) = fold::import(&fold::export(&p, "unit"), None, None).unwrap();
    assert_eq!(q.facets, p.facets);
    assert_eq!(q.creases, p.creases);
    assert_eq!(q.flat, p.flat);
    assert_eq!(q.folded, p.folded);
}

/// The sheet of 2 × 2 units written as FOLD and read back as a pattern scene (point forces at
/// its corners) is the miura_sheet scene: the generic pattern path against the generator's.
#[test]
fn a_sheet_through_fold_is_the_built_in_sheet() {
    use membrane::rigid::{MiuraUnit, RigidModel};
    use membrane::scene::{Actuator, ActuatorControl, Geometry, LoadPattern, PointForce};
    let mut sheet = Scene::from_file(&root().join("fmu/scenes/miura_sheet.toml")).unwrap();
    let Geometry::MiuraSheet { units, .. } = &mut sheet.geometry else {
        panic!()
    };
    *units = [2, 2];
    sheet.actuators[0].full_load = 3.0 * 12.69;
    sheet.mesh.n = 2;
    sheet.mesh.crease_grading = 1.0;
    let q = RigidModel::new(&sheet, law()).unwrap().rest_coordinate();
    sheet.simulation.fidelity = Fidelity::Flexible;
    let unit = MiuraUnit::new(0.05, 104f64.to_radians());
    let generated = membrane::rigid::sheet::sheet_pattern(&unit, q, [2, 2]);
    let (p, _) = fold::import(&fold::export(&generated, "sheet"), None, None).unwrap();
    let (f1, f4) = unit.force_directions();
    let t = (52f64).to_radians().tan();
    let mut pattern_scene = sheet.clone();
    pattern_scene.geometry = Geometry::from_pattern(&membrane::pattern::Pattern {
        names: generated.names.clone(),
        ..p
    });
    let force = |at: &str, f: [f64; 3]| PointForce {
        at: at.into(),
        force: f,
    };
    pattern_scene.actuators = vec![Actuator {
        name: "F1".into(),
        pattern: LoadPattern::PointForces,
        full_load: sheet.actuators[0].full_load,
        control: ActuatorControl::Force,
        reaction: None,
        forces: vec![
            force("corner_F", f1),
            force("corner_G", [f1[0], -f1[1], f1[2]]),
            force("corner_E", [f4[0] * t, f4[1] * t, 0.0]),
            force("corner_H", [f4[0] * t, -f4[1] * t, 0.0]),
        ],
        edge_forces: Vec::new(),
    }];
    pattern_scene.validate().unwrap();
    let mut a = FlexibleModel::new(&sheet, law()).unwrap();
    let mut b = FlexibleModel::new(&pattern_scene, law()).unwrap();
    for f in [0.0, 10.0, 38.07] {
        if f > 0.0 {
            a.step(&[f], 1.0).unwrap();
            b.step(&[f], 1.0).unwrap();
        }
        let (x, y) = (a.outputs(), b.outputs());
        println!("F1 = {f} N: rho {:.15} / {:.15}", x.rho, y.rho);
        assert!(rel(y.rho, x.rho) < 1e-9, "F1 = {f}: rho");
        assert!(rel(y.e_strain, x.e_strain) < 1e-8, "F1 = {f}: E_strain");
        // Same crease order (the export keeps the pattern's).
        for (s, u) in x.theta.iter().zip(&y.theta) {
            assert!(rel(*u, *s) < 1e-9, "F1 = {f}: theta");
        }
    }
}

/// Two actuators (F1 at F and G, F4 at E and H, each its own input): a step moves linearly in
/// input space. At F4 = F1·tan(γ0/2) the pattern is the one-actuator unit; the equilibrium at
/// given inputs does not depend on the path through input space (stable, elastic, no snap).
/// (With F1 alone, pulling F and G towards −x against the support at o, the path following
/// finds no stable equilibrium beyond about 0.1 N, not investigated: not a path for this check.)
#[test]
fn two_actuators_move_linearly_in_input_space() {
    use membrane::scene::{Actuator, ActuatorControl, LoadPattern, PointForce};
    let one = Scene::from_file(&root().join("tests/data/miura_unit_fold.toml")).unwrap();
    let t = (52f64).to_radians().tan();
    let mut two = one.clone();
    let forces = &one.actuators[0].forces;
    let unit = |f: &PointForce, s: f64| PointForce {
        at: f.at.clone(),
        force: f.force.map(|c| c * s),
    };
    two.actuators = vec![
        Actuator {
            name: "F1".into(),
            pattern: LoadPattern::PointForces,
            full_load: 12.69,
            control: ActuatorControl::Force,
            reaction: None,
            forces: vec![unit(&forces[0], 1.0), unit(&forces[1], 1.0)],
            edge_forces: Vec::new(),
        },
        Actuator {
            name: "F4".into(),
            pattern: LoadPattern::PointForces,
            full_load: 12.69 * t,
            control: ActuatorControl::Force,
            reaction: None,
            forces: vec![unit(&forces[2], 1.0 / t), unit(&forces[3], 1.0 / t)],
            edge_forces: Vec::new(),
        },
    ];
    two.validate().unwrap();
    let mut a = FlexibleModel::new(&one, law()).unwrap();
    let mut b = FlexibleModel::new(&two, law()).unwrap();
    let mut c = FlexibleModel::new(&two, law()).unwrap();
    assert_eq!(b.state().inputs.len(), 2);
    assert_eq!(b.n_inputs(), 2);
    assert!(b.step(&[1.0], 1.0).is_err(), "one input for two actuators");
    // Its own state is accepted back (as the FMU does at initialization and on a restore).
    let st = b.state().clone();
    b.set_state(st).unwrap();
    for f in [2.0, 6.345] {
        a.step(&[f], 1.0).unwrap();
        // Input derivatives, one per input (quasi-static: the end of the step counts).
        let (u0, u1) = (b.state().inputs[0], b.state().inputs[1]);
        b.step_ramp(&[u0, u1], &[f - u0, f * t - u1], 1.0).unwrap();
        // c: through (F1, 0.8·F1·tan(γ0/2)) (its unbalanced x force held by the support at o).
        c.step(&[f, 0.8 * f * t], 1.0).unwrap();
        c.step(&[f, f * t], 1.0).unwrap();
        let (x, y, z) = (a.outputs(), b.outputs(), c.outputs());
        println!(
            "F1 = {f} N: rho {:.12} (one input) / {:.12} (two, together) / {:.12} (two, one after the other)",
            x.rho, y.rho, z.rho
        );
        for (p, q) in [(&x, &y), (&x, &z)] {
            assert!(rel(q.rho, p.rho) < 1e-7, "rho");
            for (s, u) in p.theta.iter().zip(&q.theta) {
                assert!(rel(*u, *s) < 1e-6, "theta");
            }
        }
        // The work of the actuators at the step ends covers the stored energy.
        assert!(y.w_ext >= y.e_strain + y.e_crease - a.outputs().e_crease.min(0.0) - 1e-12);
        assert!(y.e_dissipated >= -1e-12 && z.e_dissipated >= -1e-12);
    }
}

/// A crease law per crease (pattern scenes: `crease_law.laws` by name, `creases[k].law`).
#[test]
fn creases_take_their_own_laws() {
    use membrane::scene::Geometry;
    use membrane::simulation;
    let dir = std::env::temp_dir().join(format!("membrane-laws-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The default law, and one twice as stiff (M × 2).
    let text = std::fs::read_to_string(root().join("fmu/scenes/crease_law.csv")).unwrap();
    std::fs::write(dir.join("crease_law.csv"), &text).unwrap();
    std::fs::write(dir.join("same.csv"), &text).unwrap();
    let stiff = scaled_law(&text, 2.0);
    std::fs::write(dir.join("stiff.csv"), stiff).unwrap();
    let base = Scene::from_file(&root().join("tests/data/miura_unit_fold.toml")).unwrap();
    let with = |laws: &[(&str, &str)], on: &[(usize, &str)], main: &str| {
        let mut s = base.clone();
        s.crease_law.file = main.into();
        s.crease_law.laws = laws
            .iter()
            .map(|(n, f)| (n.to_string(), f.to_string()))
            .collect();
        if let Geometry::Pattern { creases, .. } = &mut s.geometry {
            for (k, name) in on {
                creases[*k].law = Some(name.to_string());
            }
        }
        s.validate().unwrap();
        let mut m = simulation::build(&s, &dir).unwrap();
        m.step(&[6.345], 1.0).unwrap();
        m.outputs()
    };
    let plain = with(&[], &[], "crease_law.csv");
    // Crease k of the FOLD scene in x order: x3 = the crease from o (0) to C (3).
    let p = base.geometry.pattern().unwrap();
    let x = |v: usize| p.creases.iter().position(|c| c.vertices == [0, v]).unwrap();
    // The same law under another name: the same numbers, bit for bit.
    let same = with(&[("same", "same.csv")], &[(x(3), "same")], "crease_law.csv");
    assert_eq!(same.rho, plain.rho);
    assert_eq!(same.theta, plain.theta);
    // Every crease on the stiff law is the scene whose law is the stiff one.
    let all: Vec<(usize, &str)> = (0..4).map(|k| (k, "stiff")).collect();
    let a = with(&[("stiff", "stiff.csv")], &all, "crease_law.csv");
    let b = with(&[], &[], "stiff.csv");
    assert_eq!(a.rho, b.rho);
    assert_eq!(a.theta, b.theta);
    assert_eq!(a.e_crease, b.e_crease);
    // x3 alone stiffer: it stays more folded than in the plain unit and the unit deploys less.
    let c = with(
        &[("stiff", "stiff.csv")],
        &[(x(3), "stiff")],
        "crease_law.csv",
    );
    println!(
        "theta3 {:.3} deg (plain) / {:.3} deg (x3 stiff), rho {:.5} / {:.5}",
        plain.theta[x(3)].to_degrees(),
        c.theta[x(3)].to_degrees(),
        plain.rho,
        c.rho
    );
    assert!(c.theta[x(3)] < plain.theta[x(3)] - 1e-3);
    assert!(c.rho < plain.rho);
    // A name that is not loaded is refused by the scene, naming the key.
    let mut bad = base.clone();
    if let Geometry::Pattern { creases, .. } = &mut bad.geometry {
        creases[0].law = Some("soft".into());
    }
    let e = bad.validate().unwrap_err();
    assert_eq!(e.key, "geometry.creases[0].law", "{e}");
}

/// The FMU of a pattern scene with a named law ships that law by its file name, and the
/// scene it packs builds the same model.
#[test]
fn an_fmu_ships_the_named_laws() {
    use membrane::scene::Geometry;
    use std::io::Read;
    let dir = std::env::temp_dir().join(format!("membrane-fmu-laws-{}", std::process::id()));
    let sub = dir.join("laws");
    std::fs::create_dir_all(&sub).unwrap();
    let text = std::fs::read_to_string(root().join("fmu/scenes/crease_law.csv")).unwrap();
    std::fs::write(dir.join("crease_law.csv"), &text).unwrap();
    let stiff = scaled_law(&text, 3.0);
    std::fs::write(sub.join("stiff.csv"), stiff).unwrap();
    let mut s = Scene::from_file(&root().join("tests/data/miura_unit_fold.toml")).unwrap();
    s.name = "FoldLaws".into();
    s.crease_law.file = "crease_law.csv".into();
    s.crease_law
        .laws
        .insert("stiff".into(), "laws/stiff.csv".into());
    if let Geometry::Pattern { creases, .. } = &mut s.geometry {
        creases[2].law = Some("stiff".into());
    }
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, s.to_toml_string()).unwrap();
    let lib = root().join("target/release/libmembrane.so");
    let fmu = membrane::fmi::package::build_fmu(&scene_path, &lib, &dir.join("out")).unwrap();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let unpacked = dir.join("unpacked");
    std::fs::create_dir_all(&unpacked).unwrap();
    for name in [
        "resources/scene.toml",
        "resources/crease_law.csv",
        "resources/stiff.csv",
    ] {
        let mut f = zip
            .by_name(name)
            .unwrap_or_else(|_| panic!("{name} in the FMU"));
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        std::fs::write(unpacked.join(name.trim_start_matches("resources/")), bytes).unwrap();
    }
    let packed = Scene::from_file(&unpacked.join("scene.toml")).unwrap();
    assert_eq!(packed.crease_law.laws["stiff"], "stiff.csv");
    let mut a = membrane::simulation::build(&s, &dir).unwrap();
    let mut b = membrane::simulation::build(&packed, &unpacked).unwrap();
    a.step(&[4.0], 1.0).unwrap();
    b.step(&[4.0], 1.0).unwrap();
    assert_eq!(a.outputs().theta, b.outputs().theta);
}

/// A FOLD file without a folded form is folded rigidly by its `edges_foldAngle`: the unit and a
/// 3 × 3 sheet (loops of facets around 25 interior vertices) come out congruent to the folded
/// forms the angles were read from; angles that do not close are refused naming a vertex.
#[test]
fn fold_angles_alone_fold_the_pattern_rigidly() {
    let unit_text = std::fs::read_to_string(root().join("tests/data/miura_unit.fold")).unwrap();
    let sheet = membrane::rigid::sheet::sheet_pattern(
        &membrane::rigid::MiuraUnit::new(0.05, 104f64.to_radians()),
        0.7,
        [3, 3],
    );
    let sheet_text = fold::export(&sheet, "sheet");
    for text in [unit_text, sheet_text] {
        let (framed, _) = fold::import(&text, None, None).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v.as_object_mut().unwrap().remove("file_frames");
        let (folded, report) = fold::import(&v.to_string(), None, None).unwrap();
        assert_eq!(report.frame, None);
        // Congruent: every pair of vertices at the same distance.
        let d = |p: &[[f64; 3]], i: usize, j: usize| {
            ((p[i][0] - p[j][0]).powi(2)
                + (p[i][1] - p[j][1]).powi(2)
                + (p[i][2] - p[j][2]).powi(2))
            .sqrt()
        };
        let n = framed.folded.len();
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in 0..i {
                worst = worst.max((d(&framed.folded, i, j) - d(&folded.folded, i, j)).abs());
            }
        }
        println!("{n} vertices: largest distance difference {worst:.2e} m");
        assert!(worst < 1e-12, "{worst}");
        let (a, b) = (framed.rest_folds().unwrap(), folded.rest_folds().unwrap());
        for (x, y) in a.iter().zip(&b) {
            assert!((x.0 - y.0).abs() < 1e-10 && x.1 == y.1);
        }
        // One crease's angle off by a degree: the folding no longer closes.
        let k = v["edges_assignment"]
            .as_array()
            .unwrap()
            .iter()
            .position(|a| a == "M" || a == "V")
            .unwrap();
        let a0 = v["edges_foldAngle"][k].as_f64().unwrap();
        v["edges_foldAngle"][k] = (a0 + a0.signum()).into();
        let e = fold::import(&v.to_string(), None, None).unwrap_err().0;
        assert!(e.contains("do not close around vertex"), "{e}");
    }
}

/// An edge force of a pattern actuator acts along the boundary side it names: its consistent
/// load sums to the force per length times the side's length, with its centroid at the side's
/// midpoint (rest state); a unit deploys under edge forces alone; a side that is not on the
/// boundary is refused, naming it.
#[test]
fn an_edge_force_acts_on_the_boundary_side_it_names() {
    use membrane::mesh::slot;
    use membrane::scene::EdgeForce;
    use nalgebra::Vector3;
    let base = Scene::from_file(&root().join("tests/data/miura_unit_fold.toml")).unwrap();
    let p = base.geometry.pattern().unwrap();
    let at = |n: &str| Vector3::from(p.folded[p.vertex(n).unwrap()]);
    let f = [0.3, -0.2, 0.1];
    let mut sc = base.clone();
    sc.actuators[0].forces.clear();
    sc.actuators[0].edge_forces = vec![EdgeForce {
        edge: ["E".into(), "A".into()],
        force_per_length: f,
    }];
    sc.validate().unwrap();
    let m = FlexibleModel::new(&sc, law()).unwrap();
    let mesh = &m.sys.mesh;
    let (mut total, mut moment) = (Vector3::zeros(), Vector3::zeros());
    for node in 0..mesh.num_nodes {
        let fnode = Vector3::from_fn(|c, _| m.sys.load_full[slot(node, c)]);
        total += fnode;
        moment += mesh.reference_position(node) * fnode.dot(&Vector3::from(f).normalize());
    }
    let len = (at("E") - at("A")).norm();
    let expect = Vector3::from(f) * len;
    assert!(
        (total - expect).norm() < 1e-12 * expect.norm(),
        "{total} vs {expect}"
    );
    let centroid = moment / total.norm();
    let mid = 0.5 * (at("E") + at("A"));
    assert!((centroid - mid).norm() < 1e-12, "{centroid} vs {mid}");
    // Deploying under edge forces alone: each corner force of the unit spread, half and half,
    // over the two boundary sides at its corner.
    let mut pull = base.clone();
    let dir = |k: usize| base.actuators[0].forces[k].force;
    let side = |a: &str, b: &str, d: [f64; 3]| EdgeForce {
        edge: [a.into(), b.into()],
        force_per_length: d.map(|c| 0.5 * c / len),
    };
    pull.actuators[0].forces.clear();
    pull.actuators[0].edge_forces = vec![
        side("B", "F", dir(0)),
        side("F", "C", dir(0)),
        side("C", "G", dir(1)),
        side("G", "D", dir(1)),
        side("A", "E", dir(2)),
        side("E", "B", dir(2)),
        side("D", "H", dir(3)),
        side("H", "A", dir(3)),
    ];
    pull.validate().unwrap();
    let mut m = FlexibleModel::new(&pull, law()).unwrap();
    let rho0 = m.outputs().rho;
    m.step(&[2.0], 1.0).unwrap();
    let o = m.outputs();
    println!("edge forces at input 2 (the corner forces of F1 = 2 N spread over the sides): rho {rho0:.4} -> {:.4}", o.rho);
    assert!(o.rho > rho0 + 0.05, "{} -> {}", rho0, o.rho);
    assert!(o.w_ext > 0.0);
    // A crease is not a boundary side.
    let mut inner = sc.clone();
    inner.actuators[0].edge_forces[0].edge = ["o".into(), "A".into()];
    let e = FlexibleModel::new(&inner, law())
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("not on the pattern's boundary") && e.contains("o to A"),
        "{e}"
    );
    // A vertex the pattern does not have is refused by the scene, naming the key.
    let mut unknown = sc.clone();
    unknown.actuators[0].edge_forces[0].edge[1] = "Z".into();
    let e = unknown.validate().unwrap_err().to_string();
    assert!(e.contains("actuators[0].edge_forces[0].edge"), "{e}");
}
