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
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("increasing t"));
}
