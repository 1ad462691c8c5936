//! Running plate scenes (`membrane run SCENE --static` and `--mode dynamic`): the static load
//! path and the time integration of a [`PlateProblem`], on top of the model
//! ([`crate::problem`]) and the solvers ([`crate::solve`]).

use nalgebra::Vector3;

use crate::problem::{PlateProblem, StaticModel};

/// Solves a static plate scene: load stepping λ = 0 → 1 with the scene's solver settings;
/// `on_step` after every converged step. Returns the model and the final unknowns.
pub fn solve_plate_scene(
    sc: &crate::scene::plate::PlateScene,
    on_step: impl FnMut(&crate::solve::path::StepRecord, &[f64]),
) -> Result<(StaticModel, Vec<f64>, crate::solve::path::PathReport), String> {
    use crate::solve::linear::SparseSolver;
    use crate::solve::newton::NewtonOptions;
    use crate::solve::path::{solve_path, PathOptions};
    let problem = sc.to_problem().map_err(|e| e.to_string())?;
    let mut model = StaticModel::try_new(&problem).map_err(|e| e.to_string())?;
    let mut solver = SparseSolver::new(&model.pattern).map_err(|e| format!("{e:?}"))?;
    let mut x = model.initial_state();
    let opts = PathOptions {
        initial_increment: sc.solver.initial_increment,
        max_increment: sc.solver.max_increment,
        newton: NewtonOptions {
            tol_residual: sc.solver.tolerance,
            ..NewtonOptions::default()
        },
        ..PathOptions::default()
    };
    let report = solve_path(&mut model, &mut solver, &mut x, &opts, on_step)
        .map_err(|e| format!("the load path could not be followed: {e}"))?;
    Ok((model, x, report))
}

/// What [`integrate_plate`] hands to its caller at each sample time.
pub struct PlateSample<'a> {
    /// Time (s).
    pub t: f64,
    pub model: &'a StaticModel,
    pub integrator: &'a crate::solve::dynamics::Integrator,
    pub state: &'a crate::solve::dynamics::DynState,
}

/// Integrates a plate problem in time from rest in its reference configuration, its loads held
/// at full value (λ = 1) from t = 0 together with the body force `gravity` (m/s²), and calls
/// `on_sample` at t = 0 and every `sample` seconds to `t_end` (the integrator lands on each).
/// `size` (m) scales the integrator tolerance. Returns the model, the integrator (counters)
/// and the final state.
pub fn integrate_plate(
    problem: &PlateProblem,
    gravity: Vector3<f64>,
    size: f64,
    opts: crate::solve::dynamics::IntegratorOptions,
    t_end: f64,
    sample: f64,
    mut on_sample: impl FnMut(&PlateSample),
) -> Result<
    (
        StaticModel,
        crate::solve::dynamics::Integrator,
        crate::solve::dynamics::DynState,
    ),
    String,
> {
    use crate::solve::dynamics::{DynState, Integrator};
    if !(sample > 0.0 && t_end >= 0.0 && t_end.is_finite()) {
        return Err(format!(
            "need a positive sample step and a finite end time (got {sample}, {t_end})"
        ));
    }
    if problem
        .loads
        .iter()
        .any(|l| matches!(l, crate::problem::Load::FollowerEdgeMoment { .. }))
    {
        return Err(
            "follower edge moments are for static runs (`--static`); in time an edge moment is the dead one (follower = false)"
                .into(),
        );
    }
    let mut sys = StaticModel::try_new(problem).map_err(|e| e.to_string())?;
    let q0 = sys.initial_state();
    let g = sys.gravity_load(gravity);
    let mass = sys.mass_matrix();
    let mut integ =
        Integrator::new(&mut sys, mass, g, size, &q0, opts).map_err(|e| e.to_string())?;
    let n = q0.len();
    let mut st = DynState {
        q: q0,
        v: vec![0.0; n],
        ..DynState::default()
    };
    let samples = (t_end / sample).round() as usize;
    for k in 0..=samples {
        if k > 0 {
            let t = (k as f64 * sample).min(t_end);
            integ
                .advance(&mut sys, &mut st, t, &|_| 1.0)
                .map_err(|e| e.to_string())?;
        }
        on_sample(&PlateSample {
            t: st.t,
            model: &sys,
            integrator: &integ,
            state: &st,
        });
    }
    Ok((sys, integ, st))
}
