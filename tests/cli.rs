//! The command-line tool: an input history given as a CSV drives `membrane run` like the
//! built-in ramp it samples.

use std::process::Command;

fn run(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_membrane"))
        .args(args)
        .output()
        .expect("membrane runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn an_input_history_reproduces_the_linear_ramp() {
    let root = env!("CARGO_MANIFEST_DIR");
    let scene = format!("{root}/fmu/scenes/miura.toml");
    let dir = std::env::temp_dir().join(format!("membrane-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("ramp.csv");
    // The same ramp as --time 1 with the full load 12.69 N, sampled at other points.
    std::fs::write(&csv, "t,F1\n0,0\n0.25,3.1725\n1,12.69\n").unwrap();
    for mode in ["quasistatic", "dynamic"] {
        let common = [
            "run", &scene, "--mode", mode, "--time", "1", "--step", "0.1",
        ];
        let a = run(&common);
        let mut with_input: Vec<&str> = common.to_vec();
        let p = csv.to_str().unwrap();
        with_input.extend(["--input", p]);
        let b = run(&with_input);
        let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
        assert_eq!(la.len(), 12);
        assert_eq!(lb.len(), 12);
        for (x, y) in la.iter().zip(&lb) {
            let (vx, vy): (Vec<f64>, Vec<f64>) = (
                x.split(',').filter_map(|v| v.parse().ok()).collect(),
                y.split(',').filter_map(|v| v.parse().ok()).collect(),
            );
            assert_eq!(vx.len(), vy.len());
            for (p, q) in vx.iter().zip(&vy) {
                assert!(
                    (p - q).abs() <= 1e-9 * p.abs().max(1.0),
                    "{mode}: {x} vs {y}"
                );
            }
        }
    }
    // A history that is not increasing in t is refused with the file's name.
    std::fs::write(&csv, "t,F1\n0,0\n0,1\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_membrane"))
        .args(["run", &scene, "--input", csv.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "bad input");
    assert!(String::from_utf8_lossy(&out.stderr).contains("increasing t"));
}

/// Exit status: 0 success, 1 a solve without a (stable) solution, 2 bad input or usage.
#[test]
fn exit_status_tells_failures_apart() {
    let root = env!("CARGO_MANIFEST_DIR");
    let scene = format!("{root}/fmu/scenes/miura.toml");
    let status = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_membrane"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    assert_eq!(status(&["rigid", &scene]).0, Some(0));
    let (c, e) = status(&["run", "no/such/scene.toml"]);
    assert_eq!(c, Some(2), "{e}");
    let (c, e) = status(&["run", &scene, "--no-such-option"]);
    assert_eq!(c, Some(2), "{e}");
    let (c, e) = status(&["run", &scene, "--mesh", "abc"]);
    assert_eq!(c, Some(2), "{e}");
    // A bench's mesh outside the scene's range, or no timed steps: a failure, not a panic.
    for args in [
        &["bench", "--stepping", "0"][..],
        &["bench", "--stepping", "99999"],
        &["bench", "--stepping", "2", "--steps", "0"],
        &["bench", "--paths", "0"],
        &["bench", "--dynamics", "0"],
    ] {
        let (c, e) = status(args);
        assert_eq!(c, Some(1), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
    // The quasi-static path to the full load ends at rho = 0.9972: a plan to 0.999 has no path.
    let (c, e) = status(&["plan", &scene, "--rho-end", "0.999"]);
    assert_eq!(c, Some(1), "{e}");
    assert!(e.contains("reaches rho"), "{e}");
    // A plan FMU's name and library need the FMU.
    let (c, e) = status(&["plan", &scene, "--name", "P"]);
    assert_eq!(c, Some(2), "{e}");
    let (c, e) = status(&["plan", &scene, "--fmu", "/tmp", "--name", "1P"]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("C identifier"), "{e}");
    let (c, e) = status(&["plan", &scene, "--fmu", "/tmp", "--name", "MiuraOri"]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("would replace"), "{e}");
    // A plan scene is a table source: the commands that simulate a structure refuse it, the
    // packaging ones take it.
    let dir = std::env::temp_dir().join(format!("membrane-cli-plan-{}", std::process::id()));
    let (c, e) = status(&[
        "plan",
        &scene,
        "--samples",
        "4",
        "--fmu",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(c, Some(0), "{e}");
    let base = membrane::Scene::from_file(std::path::Path::new(&scene)).unwrap();
    let mut plan = base.clone();
    plan.name = "P".into();
    plan.plan = Some(membrane::scene::ForcePlan {
        input: "F1".into(),
        source: String::new(),
        time: vec![0.0, 1.0],
        value: vec![0.0, 1.0],
        rho: vec![0.02, 0.5],
        shift_time: 0.0,
    });
    let plan_toml = dir.join("plan.toml");
    std::fs::write(&plan_toml, plan.to_toml_string()).unwrap();
    std::fs::copy(
        format!("{root}/fmu/scenes/crease_law.csv"),
        dir.join("crease_law.csv"),
    )
    .unwrap();
    let p = plan_toml.to_str().unwrap();
    for args in [
        vec!["run", p],
        vec!["plan", p],
        vec!["study", p, "--meshes", "2"],
        vec!["rigid", p],
    ] {
        let (c, e) = status(&args);
        assert_eq!(c, Some(2), "{args:?}: {e}");
        assert!(e.contains("plan scene"), "{args:?}: {e}");
    }
    let (c, e) = status(&["model-description", p]);
    assert_eq!(c, Some(0), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `membrane run PLATE_SCENE --mode dynamic`: the falling plate's free corner falls freely at
/// first (z = −g t²/2 at 20 ms, the reference's −1.962 mm), the pinned corner stays, and the
/// energies balance (E_num ≥ 0, small).
#[test]
fn a_plate_scene_runs_in_time() {
    let root = env!("CARGO_MANIFEST_DIR");
    let scene = format!("{root}/fmu/scenes/benchmarks/falling_plate.toml");
    let out = run(&[
        "run", &scene, "--mode", "dynamic", "--time", "0.02", "--step", "0.01",
    ]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 4, "{out}");
    let head: Vec<&str> = lines[0].split(',').collect();
    let last: Vec<f64> = lines[3].split(',').map(|v| v.parse().unwrap()).collect();
    let col = |name: &str| last[head.iter().position(|h| *h == name).unwrap()];
    assert!((col("t") - 0.02).abs() < 1e-12);
    let z = col("f0c2_z");
    assert!((z + 0.5 * 9.81 * 0.02 * 0.02).abs() < 2e-5, "corner z {z}");
    assert_eq!(
        (col("f0c0_x"), col("f0c0_y"), col("f0c0_z")),
        (0.0, 0.0, 0.0)
    );
    let e_num = col("W_ext") - col("E_strain") - col("E_kinetic");
    assert!(
        e_num >= -1e-3 * col("W_ext") && e_num < 1e-2 * col("W_ext"),
        "{e_num}"
    );
}

/// CSV columns carry their units, the input's from the scene's variable table.
#[test]
fn run_csv_headers_carry_units() {
    let root = env!("CARGO_MANIFEST_DIR");
    let head = |scene: &str| {
        let out = run(&[
            "run",
            &format!("{root}/fmu/scenes/{scene}"),
            "--time",
            "1",
            "--step",
            "1",
        ]);
        out.lines().next().unwrap().to_string()
    };
    let m = head("miura.toml");
    assert!(
        m.starts_with("t_s,input_N,load_N,rho,d_e_m,theta1_deg,"),
        "{m}"
    );
    assert!(m.ends_with(",E_num_J,sigma_vm_max_Pa"), "{m}");
    let z = head("zfold.toml");
    assert!(
        z.starts_with("t_s,input_N_per_m,load_N_per_m,rho,d_e_m,"),
        "{z}"
    );
}

/// `export-fold` writes a scene's pattern that `import-fold` reads back as a `[geometry]` table
/// of the same pattern, which a scene then accepts.
#[test]
fn fold_export_and_import_round_trip_through_the_command_line() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = std::env::temp_dir().join(format!("membrane-fold-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fold = run(&[
        "export-fold",
        &format!("{root}/fmu/scenes/miura_sheet.toml"),
    ]);
    let path = dir.join("sheet.fold");
    std::fs::write(&path, &fold).unwrap();
    let v: serde_json::Value = serde_json::from_str(&fold).unwrap();
    assert_eq!(v["faces_vertices"].as_array().unwrap().len(), 36);
    let geometry = run(&["import-fold", path.to_str().unwrap()]);
    assert!(
        geometry.starts_with("[geometry]\nkind = \"pattern\""),
        "{geometry}"
    );
    assert_eq!(geometry.matches("[[geometry.creases]]").count(), 60);
    // A scene made of it (supports and forces at vertex indices) validates.
    let sheet = membrane::rigid::sheet::sheet_pattern(
        &membrane::rigid::MiuraUnit::new(0.05, 104f64.to_radians()),
        1.0,
        [3, 3],
    );
    let v = |n: &str| sheet.vertex(n).unwrap();
    let scene = format!(
        "name = \"S\"\n{geometry}\n[[supports]]\nat = \"v{}\"\nfix = [\"x\", \"y\", \"z\"]\n\n[[actuators]]\nname = \"F\"\npattern = \"point_forces\"\nfull_load = 1.0\nforces = [{{ at = \"v{}\", force = [0.0, 1.0, 0.0] }}]\n\n[simulation]\nfidelity = \"flexible\"\n",
        v("o"),
        v("corner_F")
    );
    let s = membrane::Scene::from_toml_str(&scene).unwrap();
    assert_eq!(s.geometry.n_creases(), 60);
    // Z-fold: not a pattern scene, exit status 2.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_membrane"))
        .args(["export-fold", &format!("{root}/fmu/scenes/zfold.toml")])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// `membrane run --rho-tolerance`: the measured setting is used and said on stderr (0.3: the
/// rigid model, no strain energy; 0.01: flexible 4 x 4, p = 2, the same rows as asking for it);
/// off the measured scene it warns and keeps the settings.
#[test]
fn rho_tolerance_chooses_the_run_and_says_so() {
    let root = env!("CARGO_MANIFEST_DIR");
    let scene = format!("{root}/fmu/scenes/miura.toml");
    let go = |extra: &[&str]| {
        let mut args = vec!["run", &scene, "--time", "1", "--step", "1"];
        args.extend_from_slice(extra);
        let out = Command::new(env!("CARGO_BIN_EXE_membrane"))
            .args(&args)
            .output()
            .expect("membrane runs");
        assert!(out.status.success());
        (
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8(out.stderr).unwrap(),
        )
    };
    let (rows, said) = go(&["--rho-tolerance", "0.3"]);
    assert!(said.contains("fidelity rigid"), "{said}");
    let last = rows.lines().last().unwrap();
    let strain = last.split(',').nth(13).unwrap();
    assert_eq!(strain.parse::<f64>().unwrap(), 0.0, "{last}");
    let (rows, said) = go(&["--rho-tolerance", "0.02"]);
    assert!(said.contains("mesh 4 x 4, crease grading p = 2"), "{said}");
    let (asked, _) = go(&[
        "--fidelity",
        "flexible",
        "--mesh",
        "4",
        "--crease-grading",
        "2",
    ]);
    assert_eq!(rows, asked);
    let (_, said) = go(&["--rho-tolerance", "0.01", "--young", "2e9"]);
    assert!(
        said.contains("warning") && said.contains("do not apply"),
        "{said}"
    );
    // Under displacement control the data (force-controlled ramps) do not apply: a warning, and
    // the scene's settings run.
    let u_scene = format!("{root}/fmu/scenes/miura_displacement.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_membrane"))
        .args([
            "run",
            &u_scene,
            "--displacement",
            "--rho-tolerance",
            "0.3",
            "--time",
            "1",
            "--step",
            "1",
            "--load",
            "0.001",
        ])
        .output()
        .expect("membrane runs");
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("force-controlled ramps"));
    // Settings asked for by name and a tolerance exclude each other (a usage error).
    let out = Command::new(env!("CARGO_BIN_EXE_membrane"))
        .args([
            "run",
            &scene,
            "--rho-tolerance",
            "0.01",
            "--mesh",
            "4",
            "--time",
            "1",
            "--step",
            "1",
        ])
        .output()
        .expect("membrane runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("excludes --mesh"));
}
