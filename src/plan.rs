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
