//! Driving-force planning (§4.2.2, Fig. 13): from a converged quasi-static path ρ(F), the force
//! history F(t) that makes the deployment ratio rise linearly from its initial value to a target in
//! a given time, written as a CSV in fmpy's input format (`time,<input>`).

use crate::simulation::{Model, StepError};

/// A quasi-static path: (input, ρ) at every converged step, ρ increasing.
#[derive(Clone, Debug, Default)]
pub struct Path {
    pub points: Vec<(f64, f64)>,
}

/// Records the quasi-static path of `model` under a ramp of its single input to `f_max` in
/// `steps` equal steps.
pub fn quasi_static_path(
    model: &mut dyn Model,
    f_max: f64,
    steps: usize,
) -> Result<Path, StepError> {
    let mut points = vec![(model.state().inputs[0], model.outputs().rho)];
    for k in 1..=steps {
        let f = f_max * k as f64 / steps as f64;
        model.step(&[f], 1.0)?;
        points.push((f, model.outputs().rho));
    }
    Ok(Path { points })
}

impl Path {
    /// The input at which the path reaches ρ (linear interpolation between converged steps);
    /// None outside the path or where ρ is not increasing.
    pub fn input_at(&self, rho: f64) -> Option<f64> {
        let p = &self.points;
        for w in p.windows(2) {
            let ((f0, r0), (f1, r1)) = (w[0], w[1]);
            if r1 <= r0 {
                continue;
            }
            if rho >= r0 && rho <= r1 {
                return Some(f0 + (f1 - f0) * (rho - r0) / (r1 - r0));
            }
        }
        None
    }

    /// F(t) on `n + 1` equally spaced times over [0, T] for ρ(t) = ρ0 + (ρ_end − ρ0)·t/T.
    pub fn plan(&self, rho_end: f64, duration: f64, n: usize) -> Result<Vec<(f64, f64)>, String> {
        let rho0 = self.points.first().ok_or("empty path")?.1;
        let top = self
            .points
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max);
        if rho_end > top {
            return Err(format!(
                "the path reaches rho = {top:.6} only; the target {rho_end} is beyond it"
            ));
        }
        (0..=n)
            .map(|k| {
                let t = duration * k as f64 / n as f64;
                let rho = rho0 + (rho_end - rho0) * k as f64 / n as f64;
                self.input_at(rho)
                    .map(|f| (t, f))
                    .ok_or_else(|| format!("rho = {rho} is not on the path"))
            })
            .collect()
    }
}

/// The plan as CSV in fmpy's input format.
pub fn to_csv(plan: &[(f64, f64)], input: &str) -> String {
    let mut s = format!("time,{input}\n");
    for (t, f) in plan {
        s.push_str(&format!("{t:e},{f:e}\n"));
    }
    s
}

/// The scene of a plan FMU: `scene` (the structure the plan was made for, kept as its
/// provenance) named `name`, with the plan `plan` (as from [`Path::plan`], of a linear rise of ρ
/// from `rho0` to `rho_end`) for its first actuator, and the default experiment the plan's span.
pub fn plan_scene(
    scene: &crate::scene::Scene,
    name: &str,
    plan: &[(f64, f64)],
    rho0: f64,
    rho_end: f64,
    source: &str,
) -> crate::scene::Scene {
    let mut s = scene.clone();
    let input = s.actuators[0].name.clone();
    let (t0, t1) = (plan[0].0, plan[plan.len() - 1].0);
    let n = (plan.len() - 1).max(1) as f64;
    s.name = name.into();
    s.description = format!(
        "driving-force plan for {}: {input}(t) for a linear rise of rho from {rho0:.6} to {rho_end} over {t0}..{t1} s ({source})",
        scene.name
    );
    s.simulation.rho_tolerance = 0.0;
    s.simulation.stop_time = t1;
    s.output = Default::default();
    s.plan = Some(crate::scene::ForcePlan {
        input,
        source: source.into(),
        time: plan.iter().map(|p| p.0).collect(),
        value: plan.iter().map(|p| p.1).collect(),
        rho: (0..plan.len())
            .map(|k| rho0 + (rho_end - rho0) * k as f64 / n)
            .collect(),
        shift_time: 0.0,
    });
    s
}
