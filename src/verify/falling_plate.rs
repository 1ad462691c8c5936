//! The Dufva–Shabana falling plate pendulum: a peer benchmark of the dynamics with the same
//! element and integrator family.
//!
//! Square plate 0.3 × 0.3 m, h = 0.01 m, E = 1e5 Pa, ν = 0.3, ρ = 7810 kg/m³, corner node 0 at
//! the origin with its position held (gradients free), gravity 9.81 m/s² along −z, 8×8
//! elements. Reference (`/work/shared/reference/README.md`, copied into `data/`): the position
//! of the corner opposite the pin every 10 ms to 0.5 s from Exudyn 1.13.6
//! (`ObjectANCFThinPlate`, 5×5 Gauss points, generalized-α ρ∞ = 0.9, fixed steps of 1 ms and of
//! 0.5 ms). The two reference runs differ by up to 2.7 mm between 0.25 and 0.5 s (the 1 ms run's
//! time-step error); the first 0.2 s are nearly free fall.
//!
//! Exudyn's element measures bending by `b_ab` divided by the stretches of `r_x`, `r_y`
//! ([`Curvature::StretchNormalized`]) where the paper (Eq. 18) takes `b_ab` itself; the two agree
//! until the plate stretches (the whip-over at ~0.38 s), so the comparison of the integrators is
//! made with Exudyn's measure, and the paper's measure is reported beside it.

use std::time::Instant;

use nalgebra::Vector3;

use super::CaseResult;
use crate::element::{Curvature, PlateMaterial};
use crate::mesh::facet::Refine;
use crate::mesh::Facet;
use crate::problem::{NodeCoord, PlateProblem};
use crate::simulation::plate::integrate_plate;
use crate::solve::dynamics::{IntegratorOptions, StepCounters};
use crate::solve::Counters;

const REF_1MS: &str = include_str!("data/falling_plate_exudyn_8x8.csv");
const REF_05MS: &str = include_str!("data/falling_plate_exudyn_8x8_dt0.5ms.csv");

/// Side length (m).
pub const SIDE: f64 = 0.3;

/// The reference history (t, corner position) of the 1 ms (`false`) or 0.5 ms (`true`) run.
pub fn reference(half_ms: bool) -> Vec<(f64, Vector3<f64>)> {
    let text = if half_ms { REF_05MS } else { REF_1MS };
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            (v[0], Vector3::new(v[1], v[2], v[3]))
        })
        .collect()
}

/// The plate problem on an `n × n` mesh with the bending measure `curvature` (gravity is
/// applied by the integrator).
pub fn problem(n: usize, curvature: Curvature) -> PlateProblem {
    let facet = Facet {
        origin: Vector3::zeros(),
        a: Vector3::new(SIDE, 0.0, 0.0),
        b: Vector3::new(0.0, SIDE, 0.0),
        nx: n,
        ny: n,
        grading: 1.0,
        refine: [Refine::Both; 2],
    };
    let material = PlateMaterial {
        young: 1e5,
        poisson: 0.3,
        thickness: 0.01,
        density: 7810.0,
    };
    let mut p = PlateProblem::single(facet, material);
    p.curvature = curvature;
    for coord in 0..3 {
        p.fixes.push(NodeCoord {
            facet: 0,
            node: 0,
            coord,
        });
    }
    p
}

/// One run: the corner history every 10 ms and what it cost.
#[derive(Clone, Debug)]
pub struct Run {
    /// (t, position of the corner opposite the pin).
    pub history: Vec<(f64, Vector3<f64>)>,
    /// Free unknowns of the model.
    pub unknowns: usize,
    /// Gravity work, strain energy, kinetic energy at the end (J).
    pub w_ext: f64,
    pub e_strain: f64,
    pub e_kinetic: f64,
    pub steps: StepCounters,
    pub counters: Counters,
    pub seconds: f64,
}

impl Run {
    /// Numerical dissipation E_num = W_ext − E_strain − E_kinetic at the end (J).
    pub fn e_num(&self) -> f64 {
        self.w_ext - self.e_strain - self.e_kinetic
    }

    /// Largest distance (m) from a reference history over `t0 ≤ t ≤ t1`.
    pub fn max_deviation(&self, reference: &[(f64, Vector3<f64>)], t0: f64, t1: f64) -> f64 {
        self.history
            .iter()
            .zip(reference)
            .filter(|((t, _), _)| *t >= t0 - 1e-9 && *t <= t1 + 1e-9)
            .map(|((ta, a), (tb, b))| {
                assert!((ta - tb).abs() < 1e-9, "sample times {ta} vs {tb}");
                (a - b).norm()
            })
            .fold(0.0, f64::max)
    }
}

/// Integrates the falling plate on an `n × n` mesh to `t_end` (s), sampling every 10 ms.
pub fn run(n: usize, curvature: Curvature, opts: IntegratorOptions, t_end: f64) -> Run {
    let clock = Instant::now();
    let mut history = Vec::new();
    let mut corner = None;
    let (sys, integ, st) = integrate_plate(
        &problem(n, curvature),
        Vector3::new(0.0, 0.0, -9.81),
        SIDE,
        opts,
        t_end,
        0.01,
        |s| {
            let c = *corner.get_or_insert_with(|| {
                let m = &s.model.mesh;
                m.global_node(0, m.facets[0].corner_node(2))
            });
            history.push((s.t, s.model.node_position(&s.state.q, c)));
        },
    )
    .unwrap_or_else(|e| panic!("falling plate: {e}"));
    Run {
        history,
        unknowns: st.q.len(),
        w_ext: st.w_ext,
        e_strain: sys.strain_energy(&st.q),
        e_kinetic: integ.kinetic_energy(&st.v),
        steps: integ.steps,
        counters: integ.counters,
        seconds: clock.elapsed().as_secs_f64(),
    }
}

/// The benchmark scene's settings (`fmu/scenes/benchmarks/falling_plate.toml`): the peer's
/// fixed 1 ms steps, the Newton iterations stopped at 1e-2 × 1e-3 × the side (3 μm). Measured
/// 2026-12-23 over 1 s: 2758 Newton iterations, the corner 2.77 mm from the 0.5 ms history and
/// 0.22 mm from Exudyn's 1 ms run (bounds 3 and 1 mm). A 3× looser stop: 2554 iterations but
/// 113 tangents against 72, 0.43 mm; 10× looser: 2.90 mm, at the bound. Adaptive steps at
/// 5e-5 take 1850 steps for 1.9 mm (`membrane bench --dynamics`).
pub fn scene_options() -> IntegratorOptions {
    IntegratorOptions {
        fixed_step: 1e-3,
        tolerance: 1e-3,
        ..IntegratorOptions::default()
    }
}

/// The adaptive steps of the comparison: integrator tolerance 5e-5.
pub fn adaptive_options() -> IntegratorOptions {
    IntegratorOptions {
        tolerance: 5e-5,
        ..IntegratorOptions::default()
    }
}

/// Rows: with Exudyn's bending measure ([`Curvature::StretchNormalized`]), fixed 1 ms steps
/// against the 1 ms reference (1 mm, the bound for the same integrator variant),
/// adaptive steps ([`adaptive_options`]) against the 0.5 ms reference (3 mm), and the scene's
/// settings ([`scene_options`]) against both, over the test window 0.25–0.5 s, with the energy balance of the 1 ms run (a small numerical dissipation,
/// E_num ≥ −0.1% of W_ext); and the paper's measure (Eq. 18) at 1 ms against the same
/// reference: the same within 1 mm over 0.25–0.30 s, then the plate whips over at about
/// 0.38 s with membrane strains of ~20%, where the two measures differ (bound 2 cm, see the
/// README).
pub fn cases() -> Vec<CaseResult> {
    // Fixed steps: the Newton iterations converged to 3e-9 m (tolerance × size × 1e-2).
    let fixed_opts = IntegratorOptions {
        fixed_step: 1e-3,
        tolerance: 1e-6,
        ..IntegratorOptions::default()
    };
    let exu = Curvature::StretchNormalized;
    let fixed = run(8, exu, fixed_opts, 0.5);
    // Adaptive steps at 5e-5 (1.9 mm from the 0.5 ms history; the default 1e-4 gives 3.1 mm,
    // 2e-5 0.7 mm); the scene takes the peer's fixed 1 ms steps (`scene_options`).
    let adaptive = run(8, exu, adaptive_options(), 0.5);
    let paper = run(8, Curvature::SecondFundamentalForm, fixed_opts, 0.5);
    let scene = run(8, exu, scene_options(), 0.5);
    let r1 = reference(false);
    let r05 = reference(true);
    let mesh = "8x8".to_string();
    let amesh = format!("8x8 {} steps", adaptive.steps.steps);
    let row = |case: &str, d: f64, tol: f64, mesh: &str, sec: f64| {
        CaseResult::with_error(case, 0.0, d, d, tol, mesh, sec)
    };
    let e_rel = fixed.e_num() / fixed.w_ext;
    vec![
        row(
            "falling_plate 1ms, 0.25-0.5s [m]",
            fixed.max_deviation(&r1, 0.25, 0.5),
            1e-3,
            &mesh,
            fixed.seconds,
        ),
        row(
            "falling_plate adapt, 0.25-0.5s [m]",
            adaptive.max_deviation(&r05, 0.25, 0.5),
            3e-3,
            &amesh,
            adaptive.seconds,
        ),
        row(
            "falling_plate scene 1ms, vs 0.5ms 0.25-0.5s [m]",
            scene.max_deviation(&r05, 0.25, 0.5),
            3e-3,
            &mesh,
            scene.seconds,
        ),
        row(
            "falling_plate scene 1ms, vs 1ms 0.25-0.5s [m]",
            scene.max_deviation(&r1, 0.25, 0.5),
            1e-3,
            &mesh,
            0.0,
        ),
        CaseResult::with_error(
            "falling_plate E_num/W_ext (1ms)",
            0.0,
            e_rel,
            if e_rel >= -1e-3 { e_rel } else { 1.0 },
            1e-2,
            &mesh,
            0.0,
        ),
        row(
            "falling_plate Eq.18 1ms, 0.25-0.30s [m]",
            paper.max_deviation(&r1, 0.25, 0.30),
            1e-3,
            &mesh,
            paper.seconds,
        ),
        row(
            "falling_plate Eq.18 1ms, 0.25-0.5s [m]",
            paper.max_deviation(&r1, 0.25, 0.5),
            2e-2,
            &mesh,
            0.0,
        ),
    ]
}
