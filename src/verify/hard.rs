//! Hard cases of numerical stability (issue 11): creases near flat and folded flat, limit points
//! and snaps, loads in one step, at a controller's rate and back, extreme parameters. Each case
//! runs a model and checks its expected outcome; [`run`] returns what happened, so that the same
//! code is the named test (`tests/hard_cases.rs`) and the table of `membrane hard-cases`.
//!
//! The flexible cases run small uniform meshes (2×2 elements per Miura-ori facet, 10×5 on the
//! Z-fold) so that they fit the test suite.

use std::time::Instant;

use crate::crease::{AnalyticLaw, CreaseLaw};
use crate::flexible::FlexibleModel;
use crate::rigid::RigidModel;
use crate::scene::{Fidelity, Scene};
use crate::simulation::{Model, StepError};

const MIURA: &str = include_str!("../../fmu/scenes/miura.toml");
const ZFOLD: &str = include_str!("../../fmu/scenes/zfold.toml");
const ROLLUP: &str = include_str!("../../fmu/scenes/benchmarks/rollup_strip.toml");
/// Full loads of the shipped scenes: F1 (N) and q (N/m).
const F_FULL: f64 = 12.69;
const Q_FULL: f64 = 1460.0;

/// What a case did.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The expected outcome was met.
    pub passed: bool,
    /// What happened, with the figures checked.
    pub detail: String,
    /// Newton iterations over the case (all models it ran).
    pub iterations: usize,
    /// Wall time (s).
    pub seconds: f64,
}

/// A named hard case.
pub struct Case {
    pub name: &'static str,
    /// Family 1–5 of the issue.
    pub family: &'static str,
    /// The expected outcome, in words.
    pub expected: &'static str,
    run: fn(&mut Work) -> Result<String, String>,
}

/// Bookkeeping of a running case.
#[derive(Default)]
struct Work {
    iterations: usize,
}

impl Work {
    fn flex(&mut self, m: &mut FlexibleModel, f: f64) -> Result<(), String> {
        let r = m.step(&[f], 1.0);
        self.iterations += m.last_iterations;
        r.map_err(|e| {
            let o = m.outputs();
            format!(
                "step to {f:e}: {e}; the last state: input {:.4}, rho {:.4}, theta {} deg",
                o.actuator_force[0],
                o.rho,
                deg(&o.theta)
            )
        })
    }
}

fn miura(fidelity: Fidelity, n: u32) -> Scene {
    let mut s = Scene::from_toml_str(MIURA).expect("built-in scene");
    s.simulation.fidelity = fidelity;
    s.mesh.n = n;
    // The cases are defined on uniform meshes, whatever the scene's default grading.
    s.mesh.crease_grading = 1.0;
    s
}

fn zfold(fidelity: Fidelity, nx: u32, ny: u32) -> Scene {
    let mut s = Scene::from_toml_str(ZFOLD).expect("built-in scene");
    s.simulation.fidelity = fidelity;
    s.mesh.nx = nx;
    s.mesh.ny = ny;
    s.mesh.crease_grading = 1.0;
    s
}

fn law() -> CreaseLaw {
    CreaseLaw::default_law()
}

/// A law sampled from `m(φ)` every 0.25° over 0°–180°.
fn sampled(m: impl Fn(f64) -> f64) -> CreaseLaw {
    let phi: Vec<f64> = (0..=720).map(|k| (0.25 * k as f64).to_radians()).collect();
    let ms = phi.iter().map(|&p| m(p)).collect();
    CreaseLaw::from_samples(phi, ms).expect("valid law")
}

fn flexible(sc: &Scene, law: CreaseLaw) -> Result<FlexibleModel, String> {
    FlexibleModel::new(sc, law).map_err(|e| format!("build: {e}"))
}

fn rigid(sc: &Scene, law: CreaseLaw) -> Result<RigidModel, String> {
    RigidModel::new(sc, law).map_err(|e| format!("build: {e}"))
}

fn finite_outputs(m: &dyn Model) -> Result<(), String> {
    let o = m.outputs();
    if o.state_outputs_finite() && o.sigma_vm_max.is_finite() {
        Ok(())
    } else {
        Err(format!("non-finite outputs: {o:?}"))
    }
}

/// Smallest eigenvalue of the flexible model's tangent at its state, relative to the largest.
fn tangent_min_eigenvalue(m: &mut FlexibleModel) -> f64 {
    let x = m.state().q.clone();
    let ev = m.sys.dense_tangent(&x).symmetric_eigenvalues();
    let max = ev.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    ev.iter().fold(f64::INFINITY, |a, &v| a.min(v)) / max
}

fn check(ok: bool, what: impl FnOnce() -> String) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(what())
    }
}

/// What a ramp of a flexible model went through.
struct Ramp {
    /// ρ at the start and after each step.
    rho: Vec<f64>,
    /// The steps (1-based) in which the path snapped.
    snapped: Vec<usize>,
    /// The smallest gap angle of any crease couple at the start and after each step
    /// ([`closest_gap`], rad).
    gap: f64,
}

/// Ramps a flexible model from its load to `f_end` in `steps` equal steps.
fn ramp_traced(
    w: &mut Work,
    m: &mut FlexibleModel,
    f_end: f64,
    steps: usize,
) -> Result<Ramp, String> {
    let f0 = m.outputs().actuator_force[0];
    let mut r = Ramp {
        rho: vec![m.outputs().rho],
        snapped: Vec::new(),
        gap: closest_gap(m),
    };
    for k in 1..=steps {
        let snaps = m.snaps;
        w.flex(m, f0 + (f_end - f0) * k as f64 / steps as f64)?;
        finite_outputs(m)?;
        r.rho.push(m.outputs().rho);
        if m.snaps > snaps {
            r.snapped.push(k);
        }
        r.gap = r.gap.min(closest_gap(m));
    }
    Ok(r)
}

/// [`ramp_traced`]'s ρ at the start and after each step.
fn ramp(w: &mut Work, m: &mut FlexibleModel, f_end: f64, steps: usize) -> Result<Vec<f64>, String> {
    Ok(ramp_traced(w, m, f_end, steps)?.rho)
}

/// Ramps a rigid model from rest to `f_end` in `steps` equal steps; ρ at rest and after each
/// step.
fn rigid_ramp(m: &mut RigidModel, f_end: f64, steps: usize) -> Result<Vec<f64>, String> {
    let mut rho = vec![m.outputs().rho];
    for k in 1..=steps {
        m.step(&[f_end * k as f64 / steps as f64], 1.0)
            .map_err(|e| e.to_string())?;
        finite_outputs(m)?;
        rho.push(m.outputs().rho);
    }
    Ok(rho)
}

/// ρ rises at every step of a ramp.
fn rising(rho: &[f64]) -> Result<(), String> {
    for k in 1..rho.len() {
        check(rho[k] > rho[k - 1], || {
            format!("rho fell at step {k}: {} -> {}", rho[k - 1], rho[k])
        })?;
    }
    Ok(())
}

/// The tangent at the model's state is positive definite: its smallest eigenvalue relative to
/// the largest.
fn stable(m: &mut FlexibleModel) -> Result<f64, String> {
    let pd = tangent_min_eigenvalue(m);
    check(pd > 0.0, || {
        format!("tangent not positive definite: {pd:e}")
    })?;
    Ok(pd)
}

/// The smallest gap angle min(θ, 2π − θ) of any crease couple (rad): how near a crease is to
/// closing completely (its facets in contact within the crease law's contact zone).
fn closest_gap(m: &FlexibleModel) -> f64 {
    m.crease_angle_stats(&m.state().q)
        .iter()
        .map(|&(_, lo, hi)| lo.min(2.0 * std::f64::consts::PI - hi))
        .fold(f64::INFINITY, f64::min)
}

fn deg(t: &[f64]) -> String {
    t.iter()
        .map(|v| format!("{:.2}", v.to_degrees()))
        .collect::<Vec<_>>()
        .join("/")
}

// ---- 1. creases near flat and folded flat ----

fn rigid_past_0999(sc: Scene, full: f64) -> Result<String, String> {
    let mut m = rigid(&sc, law())?;
    rigid_ramp(&mut m, 10.0 * full, 20)?;
    let o = m.outputs();
    check(o.rho > 0.999, || format!("rho = {}", o.rho))?;
    check(o.theta.iter().all(|t| *t < std::f64::consts::PI), || {
        format!("theta = {}", deg(&o.theta))
    })?;
    Ok(format!(
        "10 x full load: rho = {:.6}, theta = {} deg",
        o.rho,
        deg(&o.theta)
    ))
}

fn miura_rigid_past_0999(_: &mut Work) -> Result<String, String> {
    rigid_past_0999(miura(Fidelity::Rigid, 0), F_FULL)
}

fn zfold_rigid_past_0999(_: &mut Work) -> Result<String, String> {
    rigid_past_0999(zfold(Fidelity::Rigid, 0, 0), Q_FULL)
}

fn flexible_past_0999(w: &mut Work, sc: Scene, full: f64, factor: f64) -> Result<String, String> {
    let mut m = flexible(&sc, law())?;
    ramp(w, &mut m, factor * full, 20)?;
    let o = m.outputs();
    check(o.rho > 0.999, || format!("rho = {}", o.rho))?;
    let pd = stable(&mut m)?;
    Ok(format!(
        "{factor} x full load: rho = {:.5}, theta = {} deg, min eigenvalue / max {pd:.1e}",
        o.rho,
        deg(&o.theta)
    ))
}

fn miura_flexible_past_0999(w: &mut Work) -> Result<String, String> {
    flexible_past_0999(w, miura(Fidelity::Flexible, 2), F_FULL, 10.0)
}

fn zfold_flexible_past_0999(w: &mut Work) -> Result<String, String> {
    flexible_past_0999(w, zfold(Fidelity::Flexible, 10, 5), Q_FULL, 10.0)
}

/// The default law with its zero-moment angle moved to θ0 = 0.01° (φ0 = 0.005°): the rest
/// state is folded nearly flat.
pub fn nearly_flat_law() -> CreaseLaw {
    let a = AnalyticLaw {
        phi0: 0.005_f64.to_radians(),
        ..AnalyticLaw::default()
    };
    sampled(|p| a.eval(p).0)
}

fn folded_flat_rest_rigid(_: &mut Work) -> Result<String, String> {
    let mut m = rigid(&miura(Fidelity::Rigid, 0), nearly_flat_law())?;
    let rest = m.outputs();
    finite_outputs(&m)?;
    rigid_ramp(&mut m, F_FULL, 20)?;
    let o = m.outputs();
    check(rest.theta[0] < 0.1_f64.to_radians(), || {
        format!("rest theta = {}", deg(&rest.theta))
    })?;
    check(o.rho > rest.rho, || {
        format!("rho {} -> {}", rest.rho, o.rho)
    })?;
    Ok(format!(
        "rest theta = {} deg, rho {:.2e}; full load rho = {:.4}",
        deg(&rest.theta),
        rest.rho,
        o.rho
    ))
}

fn folded_flat_rest_flexible(w: &mut Work) -> Result<String, String> {
    let mut m = flexible(&miura(Fidelity::Flexible, 2), nearly_flat_law())?;
    w.iterations += m.form_finding.iterations;
    let rest = m.outputs();
    finite_outputs(&m)?;
    let Ramp { rho, gap, .. } = ramp_traced(w, &mut m, F_FULL, 20)?;
    check(gap > 0.0, || format!("a crease closed: gap {gap:e} rad"))?;
    check(rho[20] > 0.98, || format!("full load rho = {}", rho[20]))?;
    let pd = stable(&mut m)?;
    Ok(format!(
        "rest theta = {} deg; full load rho = {:.4}, min eigenvalue / max {pd:.1e}; closest to closing {:.4} deg (contact zone {:.4} deg)",
        deg(&rest.theta),
        rho[20],
        gap.to_degrees(),
        nearly_flat_law().contact().zone.to_degrees()
    ))
}

// ---- 2. limit points and snaps ----

/// The default law with a softening region: M falls by 0.25 N·m/m over φ = 15°–25° (slope
/// about −1.4 N·m/(m·rad)) and rises again after.
fn softening_law() -> CreaseLaw {
    let a = AnalyticLaw::default();
    sampled(|p| {
        let t = ((p.to_degrees() - 15.0) / 10.0).clamp(0.0, 1.0);
        let bump = 0.25 * t * t * (3.0 - 2.0 * t);
        let back = ((p.to_degrees() - 25.0) / 30.0).clamp(0.0, 1.0);
        a.eval(p).0 - bump * (1.0 - back * back * (3.0 - 2.0 * back))
    })
}

/// The default law with a stiffening tail: M grows like (φ − 30°)³ past φ = 30°, 10 N·m/m at
/// φ = 90°.
fn stiffening_law() -> CreaseLaw {
    let a = AnalyticLaw::default();
    sampled(|p| {
        let x = (p - 30.0_f64.to_radians()).max(0.0) / 60.0_f64.to_radians();
        a.eval(p).0 + 10.0 * x * x * x
    })
}

fn softening_rigid(_: &mut Work) -> Result<String, String> {
    let mut m = rigid(&miura(Fidelity::Rigid, 0), softening_law())?;
    for k in 1..=40 {
        let f = F_FULL * k as f64 / 40.0;
        match m.step(&[f], 1.0) {
            Ok(()) => finite_outputs(&m)?,
            Err(StepError::LimitPoint { input, limit_input }) => {
                let o = m.outputs();
                check(limit_input < input && limit_input > 0.0, || {
                    format!("limit {limit_input} of input {input}")
                })?;
                return Ok(format!(
                    "limit point reported at F1 = {limit_input:.4} N (asked {input:.4} N); state kept at rho = {:.4}",
                    o.rho
                ));
            }
            Err(e) => return Err(format!("F1 = {f}: {e}")),
        }
    }
    Ok(format!(
        "no limit point: full load rho = {:.4}",
        m.outputs().rho
    ))
}

/// A flexible path with `law` to the full load: every accepted step has a positive definite
/// tangent; the snaps the solver took are counted.
fn flexible_law_path(w: &mut Work, law: CreaseLaw) -> Result<String, String> {
    let mut m = flexible(&miura(Fidelity::Flexible, 2), law)?;
    let mut worst = f64::INFINITY;
    for k in 1..=20 {
        w.flex(&mut m, F_FULL * k as f64 / 20.0)?;
        finite_outputs(&m)?;
        worst = worst.min(tangent_min_eigenvalue(&mut m));
    }
    check(worst > 0.0, || {
        format!("an accepted state has min eigenvalue {worst:e}")
    })?;
    let o = m.outputs();
    Ok(format!(
        "full load: rho = {:.4}, theta = {} deg, {} snaps; smallest eigenvalue / max over the 20 steps {worst:.1e}",
        o.rho,
        deg(&o.theta),
        m.snaps
    ))
}

fn softening_flexible(w: &mut Work) -> Result<String, String> {
    flexible_law_path(w, softening_law())
}

fn stiffening_flexible(w: &mut Work) -> Result<String, String> {
    flexible_law_path(w, stiffening_law())
}

fn stiffening_rigid(_: &mut Work) -> Result<String, String> {
    let mut m = rigid(&miura(Fidelity::Rigid, 0), stiffening_law())?;
    let rho = rigid_ramp(&mut m, 10.0 * F_FULL, 20)?;
    rising(&rho)?;
    Ok(format!(
        "10 x full load: rho = {:.5}, monotone",
        rho[rho.len() - 1]
    ))
}

fn force_against_displacement(w: &mut Work) -> Result<String, String> {
    let sc = miura(Fidelity::Flexible, 2);
    let mut traced = flexible(&sc, law())?;
    let du = traced.default_du();
    let mut points = Vec::new();
    traced
        .trace_displacement(F_FULL, f64::INFINITY, du, |m, _u, f| {
            points.push((f, m.outputs().rho));
        })
        .map_err(|e| format!("displacement control: {e}"))?;
    w.iterations += traced.counters().solves;
    let mut loaded = flexible(&sc, law())?;
    // Under force control the path snaps past each limit point of the traced curve: between
    // a limit point and the load where the traced curve regains it, the two controls sit on
    // different branches. Elsewhere they are the same equilibria.
    let mut peak = 0.0f64;
    let (mut same, mut other, mut worst_same) = (0, Vec::<(f64, f64)>::new(), 0.0f64);
    let mut last_f = 0.0;
    for (k, &(f, rho)) in points.iter().enumerate() {
        peak = peak.max(f);
        let rising = k + 1 < points.len() && points[k + 1].0 > f;
        if f < peak || !rising || k % 3 != 0 || f <= last_f {
            continue;
        }
        w.flex(&mut loaded, f)?;
        last_f = f;
        let d = (loaded.outputs().rho - rho).abs();
        if d < 1e-6 {
            same += 1;
            worst_same = worst_same.max(d);
        } else {
            other.push((f, d));
        }
    }
    let worst_other = other.iter().map(|(_, d)| *d).fold(0.0f64, f64::max);
    check(
        same >= 8 && other.len() * 2 <= same && worst_other < 2e-3,
        || {
            format!(
                "{same} points agree, {} differ ({})",
                other.len(),
                listed(&other)
            )
        },
    )?;
    Ok(format!(
        "{} points traced; on the rising parts {same} agree within {worst_same:.1e} in rho, {} lie on a neighbouring stable branch within {worst_other:.1e} ({})",
        points.len(),
        other.len(),
        listed(&other)
    ))
}

fn listed(points: &[(f64, f64)]) -> String {
    points
        .iter()
        .map(|(f, d)| format!("{f:.3} N: {d:.1e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

// ---- 3. one step, a controller's rate, and back ----

fn whole_load_in_one_step(w: &mut Work) -> Result<String, String> {
    let sc = miura(Fidelity::Flexible, 2);
    let mut one = flexible(&sc, law())?;
    w.flex(&mut one, F_FULL)?;
    let mut twenty = flexible(&sc, law())?;
    ramp(w, &mut twenty, F_FULL, 20)?;
    let (a, b) = (one.outputs(), twenty.outputs());
    let dx = max_diff(&one.state().q, &twenty.state().q);
    let branch = |t: &[f64]| (t[1] - t[3]).signum();
    check(dx < 1e-6 && branch(&a.theta) == branch(&b.theta), || {
        format!(
            "end states differ by {dx:e} m; theta {} against {}",
            deg(&a.theta),
            deg(&b.theta)
        )
    })?;
    Ok(format!(
        "one step against 20: max abs dq = {dx:.1e} m, rho {:.6} / {:.6}, same branch",
        a.rho, b.rho
    ))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn controller_rate(w: &mut Work) -> Result<String, String> {
    let sc = miura(Fidelity::Flexible, 2);
    let mut fast = flexible(&sc, law())?;
    ramp(w, &mut fast, 0.5, 5)?;
    let mut slow = flexible(&sc, law())?;
    ramp(w, &mut slow, 0.5, 5)?;
    for k in 1..=1000 {
        let r = fast.step(&[0.5 + 1e-3 * k as f64], 1e-3);
        w.iterations += fast.last_iterations;
        r.map_err(|e| format!("step {k}: {e}"))?;
    }
    w.flex(&mut slow, 1.5)?;
    let dx = max_diff(&fast.state().q, &slow.state().q);
    let drho = (fast.outputs().rho - slow.outputs().rho).abs();
    check(dx < 1e-6, || {
        format!("1000 steps drift {dx:e} m from one step")
    })?;
    Ok(format!(
        "0.5 -> 1.5 N in 1000 steps of 1 mN against one step: max abs dq = {dx:.1e} m, abs drho = {drho:.1e}"
    ))
}

fn load_and_unload(w: &mut Work) -> Result<String, String> {
    let mut m = flexible(&miura(Fidelity::Flexible, 2), law())?;
    let rest = m.state().q.clone();
    let up = ramp(w, &mut m, F_FULL, 20)?;
    let down = ramp(w, &mut m, 0.0, 20)?;
    let dx = max_diff(&m.state().q, &rest);
    check(dx < 1e-6, || {
        format!("back at zero load {dx:e} m from the rest state")
    })?;
    Ok(format!(
        "rho {:.4} -> {:.4} -> {:.4}; max abs(q - q_rest) = {dx:.1e} m",
        up[0],
        up[up.len() - 1],
        down[down.len() - 1]
    ))
}

// ---- 4. extreme parameters ----

fn monotone_flexible(w: &mut Work, sc: Scene) -> Result<String, String> {
    let mut m = flexible(&sc, law())?;
    let rho = ramp(w, &mut m, F_FULL, 20)?;
    rising(&rho)?;
    let o = m.outputs();
    Ok(format!(
        "full load: rho = {:.4}, theta = {} deg, rising at every step",
        o.rho,
        deg(&o.theta)
    ))
}

fn stiff_facets(w: &mut Work) -> Result<String, String> {
    let mut sc = miura(Fidelity::Flexible, 2);
    sc.material.young *= 1e6;
    let mut flex = flexible(&sc, law())?;
    sc.simulation.fidelity = Fidelity::Rigid;
    let mut rig = rigid(&sc, law())?;
    let mut worst = 0.0f64;
    for k in 1..=20 {
        let f = F_FULL * k as f64 / 20.0;
        w.flex(&mut flex, f)?;
        rig.step(&[f], 1.0).map_err(|e| e.to_string())?;
        let tf = flex.outputs().theta[0];
        if tf.to_degrees() < 170.0 {
            let f37 = rig
                .sys
                .equilibrium_load(tf)
                .ok_or("no Eq. 37 load at the flexible theta1")?;
            worst = worst.max((f37 - f).abs() / f);
        }
    }
    check(worst < 1e-3, || format!("force error {worst:e}"))?;
    Ok(format!(
        "E x 1e6: Eq. 37 force at the flexible theta1 within {:.3}% of F1 (theta1 < 170 deg)",
        100.0 * worst
    ))
}

fn soft_facets(w: &mut Work) -> Result<String, String> {
    let mut sc = miura(Fidelity::Flexible, 2);
    sc.material.young /= 100.0;
    monotone_flexible(w, sc)
}

fn thin_film(w: &mut Work) -> Result<String, String> {
    let mut sc = miura(Fidelity::Flexible, 2);
    sc.material.h = 12.5e-6;
    monotone_flexible(w, sc)
}

fn poisson_049(w: &mut Work) -> Result<String, String> {
    let mut sc = miura(Fidelity::Flexible, 2);
    sc.material.nu = 0.49;
    monotone_flexible(w, sc)
}

fn with_sector(deg: f64, fidelity: Fidelity) -> Result<Scene, String> {
    let text = MIURA.replace(
        "sector_angle_deg = 104.0",
        &format!("sector_angle_deg = {deg:.1}"),
    );
    let mut sc = Scene::from_toml_str(&text).map_err(|e| e.to_string())?;
    sc.simulation.fidelity = fidelity;
    sc.mesh.n = 2;
    sc.mesh.crease_grading = 1.0;
    Ok(sc)
}

/// The rigid unit either deploys to the full load or reports its limit point (with γ0 near 90°
/// the rigid force law turns back: load control cannot pass it); the flexible one deploys.
fn sector(w: &mut Work, deg: f64) -> Result<String, String> {
    let mut r = rigid(&with_sector(deg, Fidelity::Rigid)?, law())?;
    let mut rigid_end = String::new();
    for k in 1..=20 {
        match r.step(&[F_FULL * k as f64 / 20.0], 1.0) {
            Ok(()) => finite_outputs(&r)?,
            Err(StepError::LimitPoint { limit_input, .. }) => {
                rigid_end = format!("rigid: limit point at F1 = {limit_input:.4} N reported");
                break;
            }
            Err(e) => return Err(format!("rigid: {e}")),
        }
    }
    if rigid_end.is_empty() {
        rigid_end = format!("rigid full load rho = {:.4}", r.outputs().rho);
    }
    // The flexible unit passes the limit point by a snap (at a fixed input the structure
    // jumps to the neighbouring stable branch), and ρ may fall at a snap between branches:
    // between steps without a snap it rises, and the full-load state is stable.
    let mut m = flexible(&with_sector(deg, Fidelity::Flexible)?, law())?;
    let Ramp { rho, snapped, gap } = ramp_traced(w, &mut m, F_FULL, 20)?;
    for k in (1..rho.len()).filter(|k| !snapped.contains(k)) {
        check(rho[k] > rho[k - 1], || {
            format!(
                "rho fell at step {k} without a snap: {} -> {}",
                rho[k - 1],
                rho[k]
            )
        })?;
    }
    let pd = stable(&mut m)?;
    let o = m.outputs();
    check(o.rho > rho[0], || {
        format!("rho {} at rest, {} at full load", rho[0], o.rho)
    })?;
    Ok(format!(
        "{rigid_end}; flexible full load: rho = {:.4}, theta = {} deg, min eigenvalue / max {pd:.1e}; snaps at steps {snapped:?}, rising between; closest to closing {:.3} deg",
        o.rho,
        self::deg(&o.theta),
        gap.to_degrees()
    ))
}

fn sector_95(w: &mut Work) -> Result<String, String> {
    sector(w, 95.0)
}

fn sector_170(w: &mut Work) -> Result<String, String> {
    sector(w, 170.0)
}

fn sector_60_refused(_: &mut Work) -> Result<String, String> {
    match with_sector(60.0, Fidelity::Rigid) {
        Ok(_) => Err("a 60 deg sector angle was accepted".into()),
        Err(e) => {
            check(
                e.contains("geometry.sector_angle_deg") && e.contains("90") && e.contains("180"),
                || format!("the refusal does not name the key and range: {e}"),
            )?;
            Ok(format!("refused: {e}"))
        }
    }
}

fn one_element_per_facet(w: &mut Work) -> Result<String, String> {
    monotone_flexible(w, miura(Fidelity::Flexible, 1))
}

fn sixteen_elements_per_facet(w: &mut Work) -> Result<String, String> {
    let mut m = flexible(&miura(Fidelity::Flexible, 16), law())?;
    w.iterations += m.form_finding.iterations;
    ramp(w, &mut m, 0.01 * F_FULL, 1)?;
    let o = m.outputs();
    Ok(format!(
        "form-found and one step to 1% of the load ({} unknowns): rho = {:.4}, theta = {} deg",
        m.state().q.len(),
        o.rho,
        deg(&o.theta)
    ))
}

fn aspect_ratio_20(w: &mut Work) -> Result<String, String> {
    // Z-fold facets 25 × 50 mm on 40 × 4 elements: 0.625 mm across the crease, 12.5 mm along.
    let sc = zfold(Fidelity::Flexible, 40, 4);
    let mut m = flexible(&sc, law())?;
    rising(&ramp(w, &mut m, Q_FULL, 10)?)?;
    let o = m.outputs();
    Ok(format!(
        "Z-fold 40x4 (elements 0.625 x 12.5 mm): full load rho = {:.4}, phi = {:.2} deg",
        o.rho,
        0.5 * o.theta[0].to_degrees()
    ))
}

fn rollup_follower_moment(w: &mut Work) -> Result<String, String> {
    // Sze et al.'s cantilever strip (L = 12, EI = 100) under M = 2πEI/L as a follower end moment.
    let sc = crate::scene::plate::PlateScene::from_toml_str(ROLLUP).map_err(|e| e.to_string())?;
    let (model, x, report) = crate::simulation::plate::solve_plate_scene(&sc, |_, _| {})?;
    w.iterations += report.steps.iter().map(|s| s.iterations).sum::<usize>();
    let (l, ei) = (12.0, 100.0);
    let m = 2.0 * std::f64::consts::PI * ei / l;
    let nodes: Vec<usize> = model.mesh.facets[0]
        .edge_nodes(1)
        .iter()
        .map(|&k| model.mesh.global_node(0, k))
        .collect();
    let d = model.mean_displacement(&x, &nodes);
    let gap = ((l + d.x).powi(2) + d.z.powi(2)).sqrt() / l;
    let de = model.strain_energy(&x) / (m * m * l / (2.0 * ei)) - 1.0;
    let detail = format!(
        "16 x 1: tip {:.2e} L from the clamp, strain energy {de:+.2e} of M^2 L / 2EI, end rotation {:.5} x 2 pi",
        gap,
        model.follower_work(&x) / m / (2.0 * std::f64::consts::PI)
    );
    if gap < 0.01 && de.abs() < 0.01 {
        Ok(detail)
    } else {
        Err(detail)
    }
}

/// Every hard case, in the order of the table.
pub fn cases() -> Vec<Case> {
    macro_rules! case {
        ($name:ident, $family:expr, $expected:expr) => {
            Case {
                name: stringify!($name),
                family: $family,
                expected: $expected,
                run: $name,
            }
        };
    }
    vec![
        case!(miura_rigid_past_0999, "1 near flat", "rho > 0.999 at 10 x F1, theta < pi, finite"),
        case!(miura_flexible_past_0999, "1 near flat", "rho > 0.999 at 10 x F1, positive definite tangent"),
        case!(zfold_rigid_past_0999, "1 near flat", "rho > 0.999 at 10 x q"),
        case!(zfold_flexible_past_0999, "1 near flat", "rho > 0.999 at 10 x q, positive definite tangent"),
        case!(folded_flat_rest_rigid, "1 folded flat", "theta0 = 0.01 deg: deploys, outputs finite"),
        case!(folded_flat_rest_flexible, "1 folded flat", "theta0 = 0.01 deg: form-finds and deploys"),
        case!(force_against_displacement, "2 limit points", "force and displacement control: the same equilibria (1e-6 in rho) on >= 2/3 of the rising points, the rest on a neighbouring branch within 2e-3"),
        case!(softening_rigid, "2 limit points", "softening law: the limit point is reported"),
        case!(softening_flexible, "2 limit points", "softening law: every accepted state stable"),
        case!(stiffening_rigid, "2 limit points", "stiffening tail: rho rises to 10 x F1"),
        case!(stiffening_flexible, "2 limit points", "stiffening tail: every accepted state stable"),
        case!(whole_load_in_one_step, "3 steps", "one step = 20 steps (1e-6 m), same branch"),
        case!(controller_rate, "3 steps", "1000 steps of 1 mN = one step (1e-6 m)"),
        case!(load_and_unload, "3 steps", "back at the rest state (1e-6 m)"),
        case!(stiff_facets, "4 parameters", "E x 1e6: rigid Eq. 37 within 0.1% (theta1 < 170 deg)"),
        case!(soft_facets, "4 parameters", "E / 100: converges, rho rises"),
        case!(thin_film, "4 parameters", "h = 12.5 um: converges, rho rises"),
        case!(poisson_049, "4 parameters", "nu = 0.49: converges, rho rises"),
        case!(sector_95, "4 parameters", "gamma0 = 95 deg: rigid deploys or reports its limit point; flexible deploys"),
        case!(sector_170, "4 parameters", "gamma0 = 170 deg: rigid deploys or reports its limit point; flexible deploys"),
        case!(sector_60_refused, "4 parameters", "gamma0 = 60 deg refused, key and range named"),
        case!(one_element_per_facet, "4 parameters", "n = 1: converges, rho rises"),
        case!(sixteen_elements_per_facet, "4 parameters", "n = 16: form-finds and converges (1% of F1)"),
        case!(aspect_ratio_20, "4 parameters", "elements 20:1: converges, rho rises"),
        case!(rollup_follower_moment, "5 large rotations", "cantilever strip closed into a circle by M = 2 pi EI / L (follower): tip at the clamp within 1% of L, strain energy M^2 L / 2EI within 1%"),
    ]
}

/// Runs the case called `name`.
///
/// # Panics
/// If there is no such case.
pub fn run(name: &str) -> Outcome {
    let case = cases()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no hard case {name}"));
    run_case(&case)
}

/// Runs one case, catching its failure as an outcome.
pub fn run_case(case: &Case) -> Outcome {
    let mut w = Work::default();
    let t = Instant::now();
    let r = (case.run)(&mut w);
    let seconds = t.elapsed().as_secs_f64();
    let (passed, detail) = match r {
        Ok(d) => (true, d),
        Err(e) => (false, e),
    };
    Outcome {
        passed,
        detail,
        iterations: w.iterations,
        seconds,
    }
}
