//! Flexible Miura-ori deployment study (§4.2.2, Fig. 12): the quasi-static path under the slope
//! force F1 from 0 to the full load for a list of facet meshes, every converged increment
//! recorded, with the rigid path for comparison.

use std::time::Instant;

use crate::crease::CreaseLaw;
use crate::flexible::{CreaseSample, FlexibleModel};
use crate::rigid::RigidModel;
use crate::scene::{Fidelity, Scene};
use crate::simulation::{Model, Outputs};

/// One converged equilibrium of a path.
#[derive(Clone, Debug)]
pub struct PathPoint {
    /// Input F1 (N).
    pub input: f64,
    pub outputs: Outputs,
    /// ‖r‖ / (tol·(‖F Q‖ + reaction) + rounding floor): the residual of the equilibrium against
    /// the solver's convergence bound (≤ 1 when converged).
    pub residual: f64,
}

/// One mesh of the study.
#[derive(Clone, Debug)]
pub struct MeshRun {
    /// Elements per facet side.
    pub n: usize,
    /// Every converged increment, from the form-found state on.
    pub points: Vec<PathPoint>,
    /// The points at the ends of the load steps (the load factors k/steps).
    pub steps: Vec<PathPoint>,
    /// Wall time of the path (s, without form-finding).
    pub seconds: f64,
    /// Newton iterations over the path.
    pub iterations: usize,
    /// Snaps: increments that moved the structure further than the path resolution even at
    /// the smallest load increment (a jump to a neighbouring stable branch).
    pub snaps: usize,
    /// Form-finding Newton iterations and residual.
    pub form_finding: (usize, f64),
    /// Largest von Mises stress of the form-found state (Pa) and where: (facet, i, j) of the
    /// element, i along the facet's first crease, j along its second (the element at o is (0, 0)).
    pub vm_max: (f64, (usize, usize, usize)),
    /// The fold angle along every crease at the ends of the load steps: (input, couples).
    pub profiles: Vec<(f64, Vec<CreaseSample>)>,
}

/// Quasi-static flexible path of `scene` with n×n elements per facet, under a ramp of its
/// actuator to the full load in `steps` load steps; None (with the message) if it fails.
pub fn flexible_path(
    scene: &Scene,
    law: &CreaseLaw,
    n: usize,
    steps: usize,
) -> Result<MeshRun, String> {
    let mut sc = scene.clone();
    sc.simulation.fidelity = Fidelity::Flexible;
    sc.mesh.n = n as u32;
    let mut m = FlexibleModel::new(&sc, law.clone()).map_err(|e| e.to_string())?;
    let full = sc.actuators[0].full_load;
    let point = |m: &mut FlexibleModel, f: f64, x: &[f64]| PathPoint {
        input: f,
        outputs: m.outputs_at(x, f),
        residual: m.residual_ratio(x, f),
    };
    let x0 = m.state().q.clone();
    let mut points = vec![point(&mut m, 0.0, &x0)];
    let mut step_points = vec![points[0].clone()];
    let mut profiles = vec![(0.0, m.crease_profile(&x0))];
    let form_finding = (m.form_finding.iterations, m.form_finding.residual);
    let (vm, el) = m.von_mises_max(&x0);
    let vm_max = (vm, (el / (n * n), el % (n * n) % n, el % (n * n) / n));
    let t = Instant::now();
    let mut iterations = 0;
    for k in 1..=steps {
        let f = full * k as f64 / steps as f64;
        m.recorder = Some(Vec::new());
        m.step(&[f], 1.0)
            .map_err(|e| format!("mesh {n}x{n}, load step {k}: {e}"))?;
        iterations += m.last_iterations;
        for (fi, x) in m.recorder.take().unwrap_or_default() {
            let p = point(&mut m, fi, &x);
            points.push(p);
        }
        let xs = m.state().q.clone();
        step_points.push(point(&mut m, f, &xs));
        profiles.push((f, m.crease_profile(&xs)));
    }
    Ok(MeshRun {
        n,
        points,
        steps: step_points,
        seconds: t.elapsed().as_secs_f64(),
        iterations,
        snaps: m.snaps,
        form_finding,
        vm_max,
        profiles,
    })
}

/// The rigid quasi-static path at the same load steps.
pub fn rigid_path(scene: &Scene, law: &CreaseLaw, steps: usize) -> Result<Vec<PathPoint>, String> {
    let mut sc = scene.clone();
    sc.simulation.fidelity = Fidelity::Rigid;
    let mut m = RigidModel::new(&sc, law.clone()).map_err(|e| e.to_string())?;
    let full = sc.actuators[0].full_load;
    let mut pts = vec![PathPoint {
        input: 0.0,
        outputs: m.outputs(),
        residual: 0.0,
    }];
    for k in 1..=steps {
        let f = full * k as f64 / steps as f64;
        m.step(&[f], 1.0).map_err(|e| e.to_string())?;
        pts.push(PathPoint {
            input: f,
            outputs: m.outputs(),
            residual: 0.0,
        });
    }
    Ok(pts)
}

/// CSV of a path: input, load factor, ρ, d_e, θ1..θ4 (deg), actuator displacements (m),
/// σ_vm,max (Pa), relative residual.
pub fn to_csv(points: &[PathPoint], full: f64) -> String {
    let mut s = String::new();
    if let Some(p) = points.first() {
        let th: Vec<String> = (1..=p.outputs.theta.len())
            .map(|i| format!("theta{i}_deg"))
            .collect();
        let u: Vec<String> = (1..=p.outputs.actuator_disp.len())
            .map(|i| format!("u{i}_m"))
            .collect();
        s.push_str(&format!(
            "F1_N,load_factor,rho,d_e_m,{},{},sigma_vm_max_Pa,residual\n",
            th.join(","),
            u.join(",")
        ));
    }
    for p in points {
        let o = &p.outputs;
        let th: Vec<String> = o
            .theta
            .iter()
            .map(|t| format!("{:.9}", t.to_degrees()))
            .collect();
        let u: Vec<String> = o.actuator_disp.iter().map(|v| format!("{v:.9e}")).collect();
        s.push_str(&format!(
            "{:.9e},{:.9e},{:.12},{:.9e},{},{},{:.6e},{:.3e}\n",
            p.input,
            p.input / full,
            o.rho,
            o.d_e,
            th.join(","),
            u.join(","),
            o.sigma_vm_max,
            p.residual
        ));
    }
    s
}

/// CSV of the crease profiles of a run: per load step and couple the input, load factor,
/// crease (1-based), distance from the vertex (m), fold angle (deg), tributary length (m).
pub fn profiles_csv(run: &MeshRun, full: f64) -> String {
    let mut s = String::from("F1_N,load_factor,crease,distance_m,theta_deg,length_m\n");
    for (f, samples) in &run.profiles {
        for c in samples {
            s.push_str(&format!(
                "{:.9e},{:.9e},{},{:.9e},{:.9},{:.9e}\n",
                f,
                f / full,
                c.crease + 1,
                c.distance,
                c.theta.to_degrees(),
                c.length
            ));
        }
    }
    s
}
