//! A planned input as a model of its own: the table source behind a plan FMU
//! (`membrane plan --fmu`). It has no physics and no inputs; its outputs are the planned input of
//! one actuator and the deployment ratio the plan aims at, read off the table at the state's
//! time ([`ForcePlan::at`]). A system simulator connects the first to the actuator input of the
//! structure's FMU.

use super::{Model, Outputs, State, StepError};
use crate::scene::{ForcePlan, Scene};

/// The table source of a scene with a `[plan]`.
pub struct PlanModel {
    plan: ForcePlan,
    /// Index of the planned actuator among the scene's actuators.
    actuator: usize,
    n_actuators: usize,
    state: State,
}

impl PlanModel {
    /// The source of `scene.plan`; `None` for a scene without one.
    pub fn new(scene: &Scene) -> Option<PlanModel> {
        let plan = scene.plan.clone()?;
        let actuator = scene.actuators.iter().position(|a| a.name == plan.input)?;
        let n_actuators = scene.actuators.len();
        Some(PlanModel {
            plan,
            actuator,
            n_actuators,
            state: State {
                inputs: vec![0.0; n_actuators],
                ..State::default()
            },
        })
    }
}

impl Model for PlanModel {
    fn state(&self) -> &State {
        &self.state
    }

    fn set_state(&mut self, s: State) -> Result<(), String> {
        let empty = [&s.q, &s.v, &s.lin, &s.path, &s.acc, &s.hist]
            .iter()
            .all(|v| v.is_empty());
        if !empty || s.inputs.len() != self.n_actuators {
            return Err("the state is not one of a plan (a time and no coordinates)".into());
        }
        self.state = s;
        Ok(())
    }

    /// Advances the time; the inputs (there are none to set) are ignored.
    fn step(&mut self, _inputs: &[f64], h: f64) -> Result<(), StepError> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(StepError::BadArgument(format!(
                "the step must be positive and finite, got {h}"
            )));
        }
        self.state.time += h;
        Ok(())
    }

    fn outputs(&self) -> Outputs {
        let (value, rho) = self.plan.at(self.state.time);
        let mut actuator_force = vec![0.0; self.n_actuators];
        actuator_force[self.actuator] = value;
        Outputs {
            rho,
            actuator_force,
            ..Outputs::default()
        }
    }

    fn n_inputs(&self) -> usize {
        self.n_actuators
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan_scene(shift: f64) -> Scene {
        let mut s = Scene::from_toml_str(include_str!("../../fmu/scenes/miura.toml")).unwrap();
        s.plan = Some(ForcePlan {
            input: "F1".into(),
            source: String::new(),
            time: vec![0.0, 1.0, 3.0],
            value: vec![0.0, 2.0, 3.0],
            rho: vec![0.1, 0.5, 0.9],
            shift_time: shift,
        });
        s.validate().unwrap();
        s
    }

    #[test]
    fn the_plan_is_linear_between_samples_and_held_beyond_them() {
        let mut m = PlanModel::new(&plan_scene(0.0)).unwrap();
        let at = |m: &PlanModel| (m.outputs().actuator_force[0], m.outputs().rho);
        assert_eq!(at(&m), (0.0, 0.1));
        let mut want = vec![];
        for (h, f, r) in [
            (0.25, 0.5, 0.2),
            (0.75, 2.0, 0.5),
            (1.0, 2.5, 0.7),
            (1.0, 3.0, 0.9),
            (5.0, 3.0, 0.9),
        ] {
            m.step(&[0.0], h).unwrap();
            want.push((f, r));
            let (gf, gr) = at(&m);
            assert!(
                (gf - f).abs() < 1e-15 && (gr - r).abs() < 1e-15,
                "{gf} {gr}"
            );
        }
        // Exactly the samples at the sample times.
        let p = plan_scene(0.0).plan.unwrap();
        for k in 0..3 {
            assert_eq!(p.at(p.time[k]), (p.value[k], p.rho[k]));
        }
        assert!(m.step(&[0.0], 0.0).is_err() && m.step(&[0.0], f64::NAN).is_err());
    }

    #[test]
    fn a_negative_shift_leads_the_plan() {
        let lead = plan_scene(-0.5).plan.unwrap();
        let plain = plan_scene(0.0).plan.unwrap();
        for t in [-1.0, 0.0, 0.2, 0.6, 1.7, 2.9, 4.0] {
            assert_eq!(lead.at(t), plain.at(t + 0.5));
        }
    }

    #[test]
    fn bad_plans_are_refused_with_the_key() {
        let bad = |f: &dyn Fn(&mut ForcePlan)| {
            let mut s = plan_scene(0.0);
            f(s.plan.as_mut().unwrap());
            s.validate().unwrap_err().key
        };
        assert_eq!(bad(&|p| p.input = "F9".into()), "plan.input");
        assert_eq!(bad(&|p| p.time = vec![0.0, 1.0, 1.0]), "plan.time");
        assert_eq!(bad(&|p| p.time.truncate(2)), "plan.value");
        assert_eq!(bad(&|p| p.rho[1] = f64::NAN), "plan.rho");
        assert_eq!(bad(&|p| p.shift_time = f64::INFINITY), "plan.shift_time");
        let mut one = plan_scene(0.0);
        let p = one.plan.as_mut().unwrap();
        p.time.truncate(1);
        p.value.truncate(1);
        p.rho.truncate(1);
        assert_eq!(one.validate().unwrap_err().key, "plan.time");
    }

    #[test]
    fn a_plan_scene_survives_its_toml() {
        let s = plan_scene(-0.01);
        let back = Scene::from_toml_str(&s.to_toml_string()).unwrap();
        assert_eq!(back, s);
    }
}
