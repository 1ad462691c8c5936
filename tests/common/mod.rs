//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The cdylib built alongside the test executable (target/<profile>/libmembrane.so).
pub fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    let lib = dir.join("libmembrane.so");
    assert!(lib.exists(), "{} not built", lib.display());
    lib
}

/// A fresh resources folder for a built-in scene: scene.toml and its crease law.
pub fn resources(scene: &str, dir: &Path) -> PathBuf {
    let res = dir.join("resources");
    std::fs::create_dir_all(&res).unwrap();
    let scenes = root().join("fmu/scenes");
    std::fs::copy(scenes.join(scene), res.join("scene.toml")).unwrap();
    std::fs::copy(scenes.join("crease_law.csv"), res.join("crease_law.csv")).unwrap();
    res
}

pub fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "membrane-test-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Property-test settings: `PROPTEST_CASES` or `default` cases; the suite draws the same cases every
/// run (`seed`), a long run picks its own with `PROPTEST_RNG_SEED`; no regression files are written.
pub fn proptest_config(default: u32, seed: u64) -> proptest::test_runner::Config {
    let base = proptest::test_runner::Config::default();
    proptest::test_runner::Config {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default),
        failure_persistence: None,
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            base.rng_seed
        } else {
            proptest::test_runner::RngSeed::Fixed(seed)
        },
        ..base
    }
}

/// A deterministic pseudo-random vector in [−1, 1] (xorshift).
pub fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 2_000_001) as f64 / 1e6 - 1.0
        })
        .collect()
}
