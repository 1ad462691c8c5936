//! Analytic rigid-panel models of the built-in scenes (fidelity = rigid): the Miura-ori unit of
//! §3.1/§4.2.1 and the single-crease Z-fold of §4.1, both one-DOF mechanisms with crease springs.

pub mod jet;
pub mod mechanism;
pub mod miura;
pub mod sheet;
pub mod zfold;

use crate::crease::CreaseLaw;
use crate::scene::{Assignment, Geometry, Mode, Scene, SceneError};
use crate::simulation::{BuildError, Model, Outputs, State, StepError};
use jet::Jet;
use mechanism::{max_distance, projected_area, Mechanism, RigidSystem, StaticError};
pub use miura::MiuraUnit;
pub use sheet::MiuraSheet;
pub use zfold::ZFold;

/// The supports each rigid model's kinematics builds in; a scene must state exactly these, and
/// may add the `optional` ones that the kinematics keeps anyway.
fn check_supports(
    scene: &Scene,
    expected: &[(&str, &str)],
    optional: &[(&str, &str)],
) -> Result<(), SceneError> {
    let mut got: Vec<(String, String)> = scene
        .supports
        .iter()
        .flat_map(|s| s.fix.iter().map(move |c| (s.at.clone(), c.clone())))
        .collect();
    got.sort();
    got.dedup();
    let mut want: Vec<(String, String)> = expected
        .iter()
        .map(|(a, c)| (a.to_string(), c.to_string()))
        .collect();
    want.sort();
    got.retain(|(a, c)| !optional.iter().any(|(oa, oc)| a == oa && c == oc));
    if got != want {
        return Err(SceneError {
            key: "supports".into(),
            message: format!(
                "the rigid model's kinematics assumes exactly the supports {expected:?} (point, component), the scene has {got:?}"
            ),
        });
    }
    Ok(())
}

/// Builds the mechanism of a scene's geometry.
pub fn mechanism_of(scene: &Scene) -> Result<Box<dyn Mechanism>, SceneError> {
    match &scene.geometry {
        Geometry::MiuraUnit {
            crease_length,
            sector_angle_deg,
            assignment,
        }
        | Geometry::MiuraSheet {
            crease_length,
            sector_angle_deg,
            assignment,
            ..
        } => {
            check_supports(
                scene,
                &[
                    ("o", "x"),
                    ("o", "y"),
                    ("o", "z"),
                    ("A", "y"),
                    ("C", "y"),
                    ("B", "z"),
                ],
                // The rigid unit folds symmetrically: D stays at z = 0 with B (the mirror image
                // of B's support, which a symmetric half model holds).
                if matches!(scene.geometry, Geometry::MiuraUnit { .. }) {
                    &[("D", "z")]
                } else {
                    &[]
                },
            )?;
            let m = MiuraUnit::new(*crease_length, sector_angle_deg.to_radians());
            // The kinematics folds x3 against the other three; the sheet may be seen from either side.
            let like = m.folds_like_x1();
            let ok = (0..4).all(|k| (assignment[k] == assignment[0]) == like[k]);
            if !ok
                || assignment
                    .iter()
                    .filter(|a| **a == Assignment::Mountain)
                    .count()
                    == 0
            {
                return Err(SceneError {
                    key: "geometry.assignment".into(),
                    message: format!(
                        "{assignment:?} is not rigidly foldable with this kinematics: x3 must be the single crease folded opposite to x1, x2, x4 ([valley, valley, mountain, valley] or its mirror)"
                    ),
                });
            }
            if let Geometry::MiuraSheet { units, .. } = &scene.geometry {
                let units = [units[0] as usize, units[1] as usize];
                let sheet = MiuraSheet::new(m, units).map_err(|e| SceneError {
                    key: "geometry".into(),
                    message: e.to_string(),
                })?;
                return Ok(Box::new(sheet));
            }
            Ok(Box::new(m))
        }
        Geometry::Pattern { .. } => Err(SceneError {
            key: "simulation.fidelity".into(),
            message: crate::scene::NO_RIGID_PATTERN.into(),
        }),
        Geometry::Zfold {
            facet_length,
            facet_width,
            ..
        } => {
            check_supports(
                scene,
                &[
                    ("crease", "x"),
                    ("crease_end", "y"),
                    ("edge1", "z"),
                    ("edge2", "z"),
                ],
                &[],
            )?;
            Ok(Box::new(ZFold {
                a: *facet_length,
                b: *facet_width,
            }))
        }
    }
}

/// A rigid-panel model in either mode.
#[derive(Debug)]
pub struct RigidModel {
    pub sys: RigidSystem,
    mode: Mode,
    tol: f64,
    /// Rest configuration and its actuator displacements (outputs are relative to it).
    q_rest: f64,
    disp_rest: Vec<f64>,
    /// Angular frequency scale of small oscillations about rest (rad/s), for integrator tolerances.
    omega: f64,
    state: State,
}

impl RigidModel {
    pub fn new(scene: &Scene, law: CreaseLaw) -> Result<RigidModel, BuildError> {
        let mech = mechanism_of(scene)?;
        if scene.actuators.len() > 1 && scene.simulation.fidelity == crate::scene::Fidelity::Rigid {
            return Err(BuildError::Scene(SceneError {
                key: "actuators".into(),
                message: format!(
                    "{} actuators: the rigid models are driven by one (their one degree of freedom has one work-conjugate load)",
                    scene.actuators.len()
                ),
            }));
        }
        let areal = scene.material.density * scene.material.h;
        let sys = RigidSystem::new(mech, law, areal);
        let q_rest = sys
            .rest_state()
            .map_err(|e| BuildError::Initial(format!("no rest state of the crease law: {e:?}")))?;
        let pose = sys.mech.pose(Jet::variable(q_rest));
        let disp_rest = pose.actuator_disp.iter().map(|u| u.v).collect();
        let (_, dq) = sys.generalized_force(q_rest, 0.0);
        let (j, _) = sys.inertia(&pose);
        let omega = (dq.abs() / j).sqrt().max(1.0);
        let state = State {
            time: 0.0,
            q: vec![q_rest],
            v: vec![0.0],
            inputs: vec![0.0; scene.actuators.len()],
            w_ext: 0.0,
            e_dissipated: 0.0,
            lin: Vec::new(),
            path: Vec::new(),
            acc: Vec::new(),
            hist: Vec::new(),
        };
        Ok(RigidModel {
            sys,
            mode: scene.simulation.mode,
            tol: scene.solver.tolerance,
            q_rest,
            disp_rest,
            omega,
            state,
        })
    }

    pub fn rest_coordinate(&self) -> f64 {
        self.q_rest
    }

    fn work_conjugate(&self, q: f64) -> f64 {
        self.sys.mech.pose(Jet::constant(q)).work_conjugate.v
    }

    /// One Dormand–Prince 5(4) step of (q, v)' = (v, a(q, v, F(τ))) with the load ramped over
    /// the step, F(τ) = load + slope·τ: (q5, v5, error estimate, the actuator's work ∫F dU by
    /// the 5th-order weights).
    fn dopri_step(&self, q: f64, v: f64, load: f64, slope: f64, h: f64) -> (f64, f64, f64, f64) {
        // The stage times: the right-hand side depends on time through the ramped load alone.
        const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
        const A: [[f64; 6]; 7] = [
            [0.0; 6],
            [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
            [
                19372.0 / 6561.0,
                -25360.0 / 2187.0,
                64448.0 / 6561.0,
                -212.0 / 729.0,
                0.0,
                0.0,
            ],
            [
                9017.0 / 3168.0,
                -355.0 / 33.0,
                46732.0 / 5247.0,
                49.0 / 176.0,
                -5103.0 / 18656.0,
                0.0,
            ],
            [
                35.0 / 384.0,
                0.0,
                500.0 / 1113.0,
                125.0 / 192.0,
                -2187.0 / 6784.0,
                11.0 / 84.0,
            ],
        ];
        const E: [f64; 7] = [
            71.0 / 57600.0,
            0.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
            -1.0 / 40.0,
        ];
        let mut kq = [0.0; 7];
        let mut kv = [0.0; 7];
        let mut kw = [0.0; 7];
        for s in 0..7 {
            let mut qs = q;
            let mut vs = v;
            for r in 0..s {
                qs += h * A[s][r] * kq[r];
                vs += h * A[s][r] * kv[r];
            }
            kq[s] = vs;
            (kv[s], kw[s]) = self
                .sys
                .acceleration_and_power(qs, vs, load + slope * C[s] * h);
        }
        let mut q5 = q;
        let mut v5 = v;
        let mut w5 = 0.0;
        let mut eq = 0.0;
        let mut ev = 0.0;
        // First same as last: the 5th-order weights are row 6 of A (b7 = 0).
        for s in 0..6 {
            q5 += h * A[6][s] * kq[s];
            v5 += h * A[6][s] * kv[s];
            w5 += h * A[6][s] * kw[s];
        }
        for s in 0..7 {
            eq += h * E[s] * kq[s];
            ev += h * E[s] * kv[s];
        }
        let err = (eq.abs() / (self.tol + self.tol * q.abs()))
            .max(ev.abs() / (self.tol * self.omega + self.tol * v.abs()));
        (q5, v5, err, w5)
    }

    /// Integrates over [0, h] with the load ramped, F(t) = load + slope·t (held where slope = 0);
    /// inelastic hard stops at the ends of the range: (q, v, energy lost at the stops, the
    /// actuator's work ∫F dU over the step).
    fn integrate(
        &self,
        mut q: f64,
        mut v: f64,
        load0: f64,
        slope: f64,
        h: f64,
    ) -> Result<(f64, f64, f64, f64), StepError> {
        let (qmin, qmax) = self.sys.mech.q_range();
        let mut t = 0.0;
        let mut dt = (0.05 / self.omega).min(h);
        let mut lost = 0.0;
        let mut work = 0.0;
        let u_start = self.work_conjugate(q);
        let mut steps = 0usize;
        // A ramped load has just stopped pressing into the stop the state rests on.
        let mut released = false;
        // A work budget: 1000 times the substeps of the nominal size 0.05/ω, so that a load that
        // makes the motion far faster than the structure's own (a fraction of a microsecond per
        // substep) ends in a refused step, not in a host that waits for hours.
        // At most 1e7 in all (about ten seconds), whatever the step size asks for.
        let budget = (1000.0 * (h / dt).ceil() + 1e5).min(1e7);
        while t < h {
            steps += 1;
            if steps as f64 > budget {
                return Err(StepError::NotConverged {
                    detail: format!(
                        "time integration needs more than {budget:.0} substeps (the budget: 1000 times the nominal count, at most 1e7) at t = {t:.6e} s of the step"
                    ),
                });
            }
            let load = load0 + slope * t;
            // Resting on a stop while the load presses into it: stays there (a held load to the
            // end of the step, a ramped one until it stops pressing).
            let at_stop = v == 0.0 && (q == qmax || q == qmin);
            if at_stop && !released {
                let (f, _) = self.sys.generalized_force(q, load);
                if (q == qmax && f >= 0.0) || (q == qmin && f <= 0.0) {
                    // Q = F·U' − R is linear in F: it changes sign at F = R/U'.
                    let release = match self.sys.equilibrium_load(q) {
                        Some(f_eq) if slope != 0.0 => (f_eq - load0) / slope,
                        _ => f64::INFINITY,
                    };
                    // Linear in time too: pressing now and released before, it presses to the
                    // end of the step.
                    if release.is_nan() || release >= h || release < t - 1e-9 * h {
                        break;
                    }
                    // Released at that time (or now, where the sign above is rounding): from
                    // there the substep is integrated without testing the sign again, so that
                    // rounding at the release time cannot hold the state on the stop.
                    t = release.max(t);
                    released = true;
                    continue;
                }
            }
            let hh = dt.min(h - t);
            let (q1, v1, err, w1) = self.dopri_step(q, v, load, slope, hh);
            if !(err.is_finite()) || err > 1.0 {
                dt = hh * (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
                if !err.is_finite() {
                    dt = hh * 0.1;
                }
                if dt < 1e-14 * h.max(1.0) {
                    return Err(StepError::NotConverged {
                        detail: format!("step size underflow at q = {q}"),
                    });
                }
                continue;
            }
            released = false;
            if q1 > qmax || q1 < qmin {
                let bound = if q1 > qmax { qmax } else { qmin };
                if q == bound && v == 0.0 {
                    // Released from this stop by rounding only: the substep still presses into
                    // it, and the state rests there through it (the sign is tested again after).
                    t += hh;
                    continue;
                }
                // Find the arrival at the stop by bisection on the substep length.
                let (mut lo, mut hi) = (0.0, hh);
                // Velocity at the end of the substep of length `hi` (v1 for the whole substep).
                let mut vb = v1;
                let mut wb = w1;
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    let (qm, vm, _, wm) = self.dopri_step(q, v, load, slope, mid);
                    if (qm - bound) * (q - bound) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                        vb = vm;
                        wb = wm;
                    }
                    if hi - lo < 1e-15 * h.max(1e-3) {
                        break;
                    }
                }
                lost += self.sys.kinetic_energy(bound, vb);
                work += wb;
                q = bound;
                v = 0.0;
                t += hi;
                continue;
            }
            q = q1;
            v = v1;
            work += w1;
            t += hh;
            dt = hh * (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
        }
        if slope == 0.0 {
            // A held load: its work is exactly F·ΔU (the quadrature above approximates it).
            work = load0 * (self.work_conjugate(q) - u_start);
        }
        Ok((q, v, lost, work))
    }

    /// One step from the present state with the load F(t) = inputs[0] + slope·(t − t_n) over it
    /// (dynamic mode; quasi-static mode takes the inputs as they are, slope 0).
    fn advance(&mut self, inputs: &[f64], slope: f64, h: f64) -> Result<(), StepError> {
        if inputs.len() != self.n_inputs() || inputs.iter().any(|x| !x.is_finite()) {
            return Err(StepError::BadArgument(format!(
                "inputs must be {} finite numbers, got {inputs:?}",
                self.n_inputs()
            )));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(StepError::BadArgument(format!(
                "step size must be positive and finite, got {h}"
            )));
        }
        let load = inputs[0];
        let (q0, v0) = (self.state.q[0], self.state.v[0]);
        let u0 = self.work_conjugate(q0);
        let (q1, v1, lost, work) = match self.mode {
            Mode::Quasistatic => {
                let q1 = self
                    .sys
                    .follow_equilibrium(q0, self.state.inputs[0], load)
                    .map_err(|e| match e {
                        StaticError::LimitPoint { load: l, .. } => StepError::LimitPoint {
                            input: load,
                            limit_input: l,
                        },
                        StaticError::NoEquilibrium => StepError::NotConverged {
                            detail: format!("no equilibrium for input {load}"),
                        },
                    })?;
                // The load is applied at the start of the step and held: the work F·ΔU exceeds
                // the stored energy by what the quasi-static assumption damps out.
                let de = self.sys.crease_energy(q1) - self.sys.crease_energy(q0);
                let w = load * (self.work_conjugate(q1) - u0);
                (q1, 0.0, w - de, w)
            }
            Mode::Dynamic => self.integrate(q0, v0, load, slope, h)?,
        };
        let s = &mut self.state;
        s.w_ext += work;
        s.e_dissipated += lost;
        s.q[0] = q1;
        s.v[0] = v1;
        s.inputs.copy_from_slice(inputs);
        s.inputs[0] += slope * h;
        s.time += h;
        Ok(())
    }
}

impl Model for RigidModel {
    fn state(&self) -> &State {
        &self.state
    }

    fn set_state(&mut self, s: State) -> Result<(), String> {
        if s.q.len() != 1
            || s.v.len() != 1
            || s.inputs.len() != self.state.inputs.len()
            || !s.lin.is_empty()
            || !s.path.is_empty()
        {
            return Err("state does not belong to this model".into());
        }
        self.state = s;
        Ok(())
    }

    fn n_inputs(&self) -> usize {
        self.state.inputs.len()
    }

    fn step(&mut self, inputs: &[f64], h: f64) -> Result<(), StepError> {
        self.advance(inputs, 0.0, h)
    }

    /// Dynamic mode integrates with the input ramped over the step, F(t) = F + Ḟ·(t − t_n), and
    /// the actuator's work ∫F dU; quasi-static mode goes to the equilibrium of the end value.
    fn step_ramp(&mut self, inputs: &[f64], slopes: &[f64], h: f64) -> Result<(), StepError> {
        match crate::simulation::ramped_inputs(inputs, slopes, h)? {
            None => self.step(inputs, h),
            Some(end) if self.mode == Mode::Quasistatic => self.step(&end, h),
            Some(_) => self.advance(inputs, slopes[0], h),
        }
    }

    fn output_derivatives(&mut self, du: &[f64]) -> Result<Outputs, String> {
        crate::simulation::check_direction(du, self.n_inputs())?;
        if self.mode != Mode::Quasistatic {
            return Err("output derivatives are provided in quasi-static mode only (in dynamic mode the outputs at a communication point do not depend on the input held over the next step)".into());
        }
        let (q, f) = (self.state.q[0], self.state.inputs[0]);
        let (qmin, qmax) = self.sys.mech.q_range();
        if q <= qmin || q >= qmax {
            // Resting on a hard stop (folded flat, or flat), held there by the stop rather than
            // by the creases: the derivative is one-sided (0 into the stop).
            return Err(format!(
                "the panels rest on a hard stop (coordinate {q:e} rad at the end of [{qmin:e}, {qmax:e}]): no derivative"
            ));
        }
        // Q(q, F) = F·U'(q) − R(q) = 0: dq = −U'·dF / (∂Q/∂q), where ∂Q/∂q < 0 (stable).
        let (_, dqq) = self.sys.generalized_force(q, f);
        let g = self.sys.mech.pose(Jet::variable(q)).work_conjugate.d;
        if dqq.is_nan() || dqq >= 0.0 {
            return Err(format!(
                "the equilibrium at input {f} is not stable (dQ/dq = {dqq:e} >= 0: a limit point): no derivative"
            ));
        }
        let dq = -g * du[0] / dqq;
        let Some(delta) = crate::simulation::difference_step(&[dq]) else {
            return Ok(crate::simulation::output_difference(
                &self.outputs(),
                &self.outputs(),
                1.0,
            ));
        };
        let saved = self.state.clone();
        let mut at = |sign: f64| {
            self.state.q[0] = q + sign * delta * dq;
            for (u, d) in self.state.inputs.iter_mut().zip(du) {
                *u = f + sign * delta * d;
            }
            self.outputs()
        };
        let (plus, minus) = (at(1.0), at(-1.0));
        self.state = saved;
        Ok(crate::simulation::output_difference(
            &plus,
            &minus,
            2.0 * delta,
        ))
    }

    fn outputs(&self) -> Outputs {
        let (q, v) = (self.state.q[0], self.state.v[0]);
        let pose = self.sys.mech.pose(Jet::variable(q));
        let (p0, n) = self.sys.mech.deployment_plane();
        Outputs {
            rho: projected_area(&pose.outline, n) / self.sys.mech.flat_area(),
            d_e: max_distance(&pose.profile, p0, n),
            theta: pose.crease_angles.iter().map(|t| t.v).collect(),
            actuator_disp: pose
                .actuator_disp
                .iter()
                .zip(&self.disp_rest)
                .map(|(u, r)| u.v - r)
                .collect(),
            actuator_force: self.state.inputs.clone(),
            e_crease: self.sys.crease_energy(q),
            e_strain: 0.0,
            e_kinetic: 0.5 * self.sys.inertia(&pose).0 * v * v,
            e_dissipated: self.state.e_dissipated,
            e_damping: 0.0,
            e_num: 0.0,
            w_ext: self.state.w_ext,
            sigma_vm_max: 0.0,
            partial: false,
        }
    }
}
