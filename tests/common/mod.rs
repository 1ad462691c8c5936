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
