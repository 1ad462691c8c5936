//! Fast benchmark cases asserting `pass` (run with `--release`).

use membrane::problem::EdgeSupport;
use membrane::verify::{self, CaseResult};

fn assert_all(rows: &[CaseResult]) {
    verify::print_table(rows);
    for r in rows {
        assert!(r.pass, "case failed: {}", r.row());
    }
}

#[test]
fn kirchhoff_simply_supported() {
    assert_all(&verify::kirchhoff::cases(
        EdgeSupport::SimplySupported,
        &[4, 8, 16],
    ));
}

#[test]
fn kirchhoff_clamped() {
    assert_all(&verify::kirchhoff::cases(
        EdgeSupport::Clamped,
        &[4, 8, 16, 32],
    ));
}

#[test]
fn sze_strip() {
    assert_all(&verify::strip::cases().0);
}

#[test]
fn cantilever_plate_frequencies() {
    assert_all(&verify::vibration::cases(16));
}

#[test]
fn skew_patch_tests() {
    let r = verify::skew::rigid_motion();
    assert!(r < 1e-10, "{r}");
    let (fi, es) = verify::skew::constant_membrane_strain();
    assert!(fi < 1e-9 && es < 1e-9, "{fi} {es}");
    let kc = verify::skew::constant_curvature();
    assert!(kc < 1e-4, "{kc}");
}

#[test]
fn rotated_strip_matches() {
    let a = verify::strip::run(0.0, 16);
    let b = verify::strip::run(30f64.to_radians(), 16);
    let (p, q) = (a.points.last().unwrap(), b.points.last().unwrap());
    assert!((p.1 - q.1).abs() < 1e-6 * p.1 && (p.2 - q.2).abs() < 1e-6 * p.2);
}
