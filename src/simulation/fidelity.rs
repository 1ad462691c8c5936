//! Fidelity from a tolerance (`simulation.rho_tolerance`, FMU parameter `rho_tolerance`): the
//! cheapest model family and mesh whose measured error in ρ meets the tolerance, from the
//! work-precision data of the shipped scenes (README, "Speed against error";
//! `scripts/precision.py`). The data hold for the scene they were measured on: where a scene
//! differs from it (material, geometry, supports, actuators, crease law, mode) the table does not
//! apply and nothing is chosen; the caller says so.

use crate::scene::{Fidelity, Geometry, Mode, Scene};

/// One measured setting: the quasi-static ramp to the full load in 20 steps, against a converged
/// reference (largest |Δρ| over the load factors 0.1, 0.15, 0.5 and 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setting {
    pub fidelity: Fidelity,
    /// Elements per facet edge (Miura-ori) or (along the deployment, along the crease) (Z-fold).
    pub mesh: (u32, u32),
    /// Crease grading p.
    pub grading: f64,
    /// Wall time of the ramp on the development machine (s, median of 3; 2026-12-18 for the
    /// Miura-ori unit, 2026-12-17 for the Z-fold).
    pub seconds: f64,
    /// Largest |Δρ| against the reference from 10% of the load on.
    pub rho_error: f64,
}

const fn s(
    fidelity: Fidelity,
    mesh: (u32, u32),
    grading: f64,
    seconds: f64,
    rho_error: f64,
) -> Setting {
    Setting {
        fidelity,
        mesh,
        grading,
        seconds,
        rho_error,
    }
}

use Fidelity::{Flexible as F, Rigid as R};

/// The Miura-ori unit (`fmu/scenes/miura.toml`; reference 16×16, p = 3, ρ = 0.97948;
/// measured 2026-12-18).
pub const MIURA: &[Setting] = &[
    s(R, (0, 0), 1.0, 0.00, 0.2814),
    s(F, (4, 4), 1.0, 1.72, 0.2019),
    s(F, (4, 4), 2.0, 1.98, 0.0105),
    s(F, (6, 6), 2.0, 2.88, 0.0055),
    s(F, (6, 6), 3.0, 2.94, 0.0021),
    s(F, (6, 6), 1.0, 4.98, 0.1258),
    s(F, (8, 8), 3.0, 7.61, 0.0013),
    s(F, (8, 8), 1.0, 10.93, 0.0736),
    s(F, (8, 8), 2.0, 11.91, 0.0014),
    s(F, (10, 10), 2.0, 16.17, 0.0009),
    s(F, (10, 10), 3.0, 21.74, 0.0007),
    s(F, (12, 12), 3.0, 24.83, 0.0005),
];

/// The Z-fold (`fmu/scenes/zfold.toml`; reference 16×30, p = 2.5, ρ = 0.99933).
pub const ZFOLD: &[Setting] = &[
    s(R, (0, 0), 1.0, 0.00, 0.0157),
    s(F, (8, 10), 2.5, 3.66, 0.0002),
    s(F, (10, 10), 1.0, 4.52, 0.0052),
    s(F, (10, 10), 2.5, 5.12, 0.0001),
    s(F, (20, 10), 1.0, 10.51, 0.0010),
    s(F, (10, 20), 2.5, 12.40, 0.0001),
    s(F, (16, 20), 2.5, 33.48, 0.00005),
];

/// How far the references themselves are converged in ρ: tolerances below are not resolved.
const MIURA_FLOOR: f64 = 5e-4;
const ZFOLD_FLOOR: f64 = 1e-4;

const MIURA_SCENE: &str = include_str!("../../fmu/scenes/miura.toml");
const ZFOLD_SCENE: &str = include_str!("../../fmu/scenes/zfold.toml");

/// What [`choose`] found.
#[derive(Clone, Debug, PartialEq)]
pub enum Choice {
    /// The scene with the chosen setting; `met` is false where no measured setting meets the
    /// tolerance (then the most accurate one is taken). `message` says which and why.
    Chosen {
        scene: Box<Scene>,
        setting: Setting,
        met: bool,
        message: String,
    },
    /// The table does not apply to this scene: why.
    NotApplicable(String),
}

/// The first difference between `scene` and the measured scene `reference` that the errors
/// depend on, named.
fn difference(scene: &Scene, reference: &Scene) -> Option<String> {
    let (a, b) = (&scene.material, &reference.material);
    if a.young != b.young || a.nu != b.nu || a.h != b.h {
        return Some(format!(
            "the material (E = {:e} Pa, nu = {}, h = {:e} m) is not the measured one (E = {:e} Pa, nu = {}, h = {:e} m)",
            a.young, a.nu, a.h, b.young, b.nu, b.h
        ));
    }
    if scene.geometry != reference.geometry {
        return Some("the geometry is not the measured one".into());
    }
    if scene.supports != reference.supports {
        return Some("the supports are not the measured ones".into());
    }
    if scene.actuators != reference.actuators {
        return Some(
            "the actuators (pattern, control or full load) are not the measured ones".into(),
        );
    }
    let law = |s: &Scene| {
        std::path::Path::new(&s.crease_law.file)
            .file_name()
            .map(|f| f.to_os_string())
    };
    if law(scene) != law(reference) || !scene.crease_law.laws.is_empty() {
        return Some(format!(
            "the crease law {:?} is not the measured one ({:?})",
            scene.crease_law.file, reference.crease_law.file
        ));
    }
    if scene.simulation.mode != Mode::Quasistatic {
        return Some("the data are for quasi-static deployment (mode = quasistatic)".into());
    }
    None
}

/// The cheapest measured setting of `scene`'s kind whose ρ error is within `tol`, applied to a
/// copy of the scene (fidelity, mesh, grading); see [`Choice`].
pub fn choose(scene: &Scene, tol: f64) -> Choice {
    let (table, text, floor, what) = match scene.geometry {
        Geometry::MiuraUnit { .. } => (MIURA, MIURA_SCENE, MIURA_FLOOR, "Miura-ori unit"),
        Geometry::Zfold { .. } => (ZFOLD, ZFOLD_SCENE, ZFOLD_FLOOR, "Z-fold"),
        _ => {
            return Choice::NotApplicable(
                "the work-precision data cover the Miura-ori unit and the Z-fold only".into(),
            )
        }
    };
    let reference = Scene::from_toml_str(text).expect("shipped scene");
    if let Some(why) = difference(scene, &reference) {
        return Choice::NotApplicable(why);
    }
    let best = table
        .iter()
        .min_by(|a, b| a.rho_error.total_cmp(&b.rho_error))
        .expect("a table");
    let cheapest = table
        .iter()
        .filter(|s| s.rho_error <= tol && tol >= floor)
        .min_by(|a, b| a.seconds.total_cmp(&b.seconds));
    let (setting, met) = match cheapest {
        Some(s) => (*s, true),
        None => (*best, false),
    };
    let mut out = scene.clone();
    out.simulation.fidelity = setting.fidelity;
    if setting.fidelity == Fidelity::Flexible {
        match scene.geometry {
            Geometry::Zfold { .. } => {
                out.mesh.nx = setting.mesh.0;
                out.mesh.ny = setting.mesh.1;
            }
            _ => out.mesh.n = setting.mesh.0,
        }
        out.mesh.crease_grading = setting.grading;
    }
    let name = match setting.fidelity {
        Fidelity::Rigid => "fidelity rigid".to_string(),
        Fidelity::Flexible => format!(
            "fidelity flexible, mesh {} x {}, crease grading p = {}",
            setting.mesh.0, setting.mesh.1, setting.grading
        ),
    };
    let measured = format!(
        "measured on the {what}: rho within {} of the converged reference from 10% of the load on, {:.2} s per ramp to the full load on the development machine",
        setting.rho_error, setting.seconds
    );
    let message = if met {
        format!("rho_tolerance = {tol}: {name} ({measured})")
    } else if tol < floor {
        format!(
            "rho_tolerance = {tol} is below what the measured data resolve ({floor}, the reference's own convergence): the most accurate measured setting is used, {name} ({measured})"
        )
    } else {
        format!(
            "rho_tolerance = {tol}: no measured setting meets it; the most accurate one is used, {name} ({measured})"
        )
    };
    Choice::Chosen {
        scene: Box::new(out),
        setting,
        met,
        message,
    }
}

/// What a run is built from: `scene` itself where `simulation.rho_tolerance` is 0, else the
/// [`choose`]n copy (or `scene` where the data do not apply), with the line to report and whether
/// it is a warning.
pub fn apply(scene: &Scene) -> (Scene, Option<(bool, String)>) {
    let tol = scene.simulation.rho_tolerance;
    if tol <= 0.0 || scene.plan.is_some() {
        return (scene.clone(), None);
    }
    match choose(scene, tol) {
        Choice::Chosen {
            scene, met, message, ..
        } => (*scene, Some((!met, message))),
        Choice::NotApplicable(why) => (
            scene.clone(),
            Some((
                true,
                format!(
                    "rho_tolerance = {tol}: the measured work-precision data do not apply ({why}); fidelity and mesh are kept as set"
                ),
            )),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn miura() -> Scene {
        Scene::from_toml_str(MIURA_SCENE).unwrap()
    }

    #[test]
    fn the_cheapest_setting_that_meets_the_tolerance_is_chosen() {
        for (tol, fidelity, mesh, p) in [
            (0.3, Fidelity::Rigid, None, None),
            (0.02, Fidelity::Flexible, Some(4), Some(2.0)),
            (0.01, Fidelity::Flexible, Some(6), Some(2.0)),
            (0.005, Fidelity::Flexible, Some(6), Some(3.0)),
            (0.003, Fidelity::Flexible, Some(6), Some(3.0)),
            (0.002, Fidelity::Flexible, Some(8), Some(3.0)),
            (0.001, Fidelity::Flexible, Some(10), Some(2.0)),
        ] {
            let Choice::Chosen {
                scene,
                setting,
                met,
                ..
            } = choose(&miura(), tol)
            else {
                panic!("applies to the shipped scene");
            };
            assert!(met && setting.rho_error <= tol, "{tol}: {setting:?}");
            // no cheaper measured setting meets it
            assert!(MIURA
                .iter()
                .all(|s| s.rho_error > tol || s.seconds >= setting.seconds));
            assert_eq!(scene.simulation.fidelity, fidelity, "{tol}");
            if let (Some(n), Some(p)) = (mesh, p) {
                assert_eq!((scene.mesh.n, scene.mesh.crease_grading), (n, p), "{tol}");
            }
        }
        // Z-fold: within 1e-3 the 8 x 10 graded mesh along and across the crease.
        let z = Scene::from_toml_str(ZFOLD_SCENE).unwrap();
        let Choice::Chosen { scene, met, .. } = choose(&z, 1e-3) else {
            panic!()
        };
        assert!(met);
        assert_eq!((scene.mesh.nx, scene.mesh.ny), (8, 10));
    }

    #[test]
    fn below_the_data_or_off_the_measured_scene_it_says_so() {
        let Choice::Chosen { met, message, .. } = choose(&miura(), 1e-4) else {
            panic!()
        };
        assert!(
            !met && message.contains("below what the measured data resolve"),
            "{message}"
        );
        let mut soft = miura();
        soft.material.young *= 0.5;
        match choose(&soft, 0.005) {
            Choice::NotApplicable(why) => assert!(why.contains("material"), "{why}"),
            c => panic!("{c:?}"),
        }
        let mut dynamic = miura();
        dynamic.simulation.mode = Mode::Dynamic;
        assert!(matches!(choose(&dynamic, 0.005), Choice::NotApplicable(_)));
    }
}
