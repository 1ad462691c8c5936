//! Timing table: per Newton iteration the median assembly, factorization and
//! solve time, and iterations per load step, for the Sze strip (16×1, full
//! path) and a 32×32 simply supported plate loaded into the membrane-stiffening
//! range (w ≈ h, one load path). Median over `repeats` runs (release build).

use std::time::Instant;

use nalgebra::Vector3;

use crate::problem::{EdgeSupport, Load, StaticModel};
use crate::solve::{solve_path, PathOptions, PathReport, SparseSolver, Timings};

/// One benchmark row.
#[derive(Clone, Debug)]
pub struct BenchRow {
    /// Problem name.
    pub name: String,
    /// Free unknowns.
    pub unknowns: usize,
    /// Stored entries of the lower tangent and of the Cholesky factor.
    pub nnz: (usize, usize),
    /// Median assembly / factorization / solve / line-search time per iteration (s).
    pub per_iteration: [f64; 4],
    /// Load steps and mean Newton iterations per step.
    pub steps: usize,
    /// Mean iterations per step.
    pub iterations_per_step: f64,
    /// Median total wall time of the path (s).
    pub total: f64,
}

fn run_path(model: &mut StaticModel, opts: &PathOptions) -> (PathReport, usize) {
    let mut solver = SparseSolver::new(&model.pattern).unwrap();
    let mut x = model.initial_state();
    let rep =
        solve_path(model, &mut solver, &mut x, opts, |_, _| {}).expect("bench path converges");
    (rep, solver.factor_nnz())
}

fn bench(
    name: &str,
    mut make: impl FnMut() -> (StaticModel, PathOptions),
    repeats: usize,
) -> BenchRow {
    let mut all = Timings::default();
    let mut totals = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let (mut model, opts) = make();
        let t = Instant::now();
        let (rep, lnnz) = run_path(&mut model, &opts);
        totals.push(t.elapsed().as_secs_f64());
        all.extend(&rep.timings);
        last = Some((rep, lnnz, model.dofs.num_free, model.pattern.nnz()));
    }
    totals.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let (rep, lnnz, n, annz) = last.unwrap();
    let its: usize = rep.steps.iter().map(|s| s.iterations).sum();
    BenchRow {
        name: name.into(),
        unknowns: n,
        nnz: (annz, lnnz),
        per_iteration: [
            all.median(|t| t.assembly),
            all.median(|t| t.factorization),
            all.median(|t| t.solve),
            all.median(|t| t.line_search),
        ],
        steps: rep.steps.len(),
        iterations_per_step: its as f64 / rep.steps.len() as f64,
        total: totals[totals.len() / 2],
    }
}

/// Runs both benchmarks.
pub fn rows(repeats: usize) -> Vec<BenchRow> {
    let strip = bench(
        "sze_strip 16x1",
        || {
            let opts = PathOptions {
                initial_increment: 0.05,
                max_increment: 0.05,
                targets: super::strip::SZE_TABLE.iter().map(|r| r.0).collect(),
                ..Default::default()
            };
            (StaticModel::new(&super::strip::problem(0.0, 16, 1)), opts)
        },
        repeats,
    );
    let plate = bench(
        "ss_plate 32x32 (w~h)",
        || {
            let m = super::kirchhoff::material();
            // q giving a linear centre deflection of one thickness.
            let q = m.thickness * m.flexural_rigidity() / super::kirchhoff::ALPHA_SS;
            let mut p = super::kirchhoff::square_problem(32, EdgeSupport::SimplySupported, 0.0);
            p.loads = vec![Load::Pressure {
                facet: 0,
                traction: Vector3::new(0.0, 0.0, q),
            }];
            (
                StaticModel::new(&p),
                PathOptions {
                    initial_increment: 0.25,
                    ..Default::default()
                },
            )
        },
        repeats,
    );
    vec![strip, plate]
}

/// Same-run timing of one numeric LLᵀ of a flat plate's tangent (n × n simply supported
/// square): faer's ordering path, which permutes the matrix at every factorization (this
/// crate's way before 2026-12-23, fourth session), against [`SparseSolver`]'s pre-permuted
/// pattern, alternately; (unknowns, nnz(K), nnz(L), median ms of each) over `repeats` (≥ 1)
/// pairs.
pub fn factorization_paths(n: usize, repeats: usize) -> (usize, usize, usize, f64, f64) {
    use crate::solve::newton::NonlinearSystem;
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::cholesky::llt::factor::LltRegularization;
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
    let p = super::kirchhoff::square_problem(n, EdgeSupport::SimplySupported, 0.0);
    let mut m = StaticModel::new(&p);
    let x = m.initial_state();
    let mut r = vec![0.0; x.len()];
    m.residual_and_tangent(&x, 0.0, &mut r);
    let values = m.tangent_values().to_vec();
    let pat = &m.pattern;
    let sa = SymbolicSparseColMat::new_checked(
        pat.n,
        pat.n,
        pat.col_ptr.clone(),
        None,
        pat.row_idx.clone(),
    );
    let chol = factorize_symbolic_cholesky(
        sa.as_ref(),
        faer::Side::Lower,
        SymmetricOrdering::Amd,
        Default::default(),
    )
    .expect("symbolic");
    let mut l = vec![0.0; chol.len_val()];
    let mut stack = MemBuffer::new(
        chol.factorize_numeric_llt_scratch::<f64>(faer::Par::Seq, Default::default()),
    );
    let mut s = SparseSolver::new(pat).expect("symbolic");
    let (mut old, mut new) = (Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        chol.factorize_numeric_llt::<f64>(
            &mut l,
            SparseColMatRef::new(sa.as_ref(), &values),
            faer::Side::Lower,
            LltRegularization::default(),
            faer::Par::Seq,
            MemStack::new(&mut stack),
            Default::default(),
        )
        .expect("a flat plate's tangent is positive definite");
        old.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        assert!(s.factorize_llt(&values));
        new.push(t.elapsed().as_secs_f64());
    }
    old.sort_by(f64::total_cmp);
    new.sort_by(f64::total_cmp);
    (
        pat.n,
        values.len(),
        s.factor_nnz(),
        old[old.len() / 2] * 1e3,
        new[new.len() / 2] * 1e3,
    )
}

/// Prints the table.
pub fn print_bench(repeats: usize) {
    println!(
        "numeric LLT of a flat plate's tangent, alternately (median of {} pairs):",
        4 * repeats + 1
    );
    println!("| plate | unknowns | nnz(K) | nnz(L) | faer permuting [ms] | pre-permuted [ms] |");
    println!("|---|---|---|---|---|---|");
    for n in [16, 24, 32] {
        let (u, k, l, a, b) = factorization_paths(n, 4 * repeats + 1);
        println!("| {n}x{n} | {u} | {k} | {l} | {a:.3} | {b:.3} |");
    }
    println!();
    println!(
        "{:<22} {:>7} {:>9} {:>9} {:>11} {:>11} {:>11} {:>11} {:>6} {:>8} {:>9}",
        "problem",
        "n",
        "nnz(K)",
        "nnz(L)",
        "assembly",
        "factor",
        "solve",
        "linesearch",
        "steps",
        "it/step",
        "total[s]"
    );
    for r in rows(repeats) {
        println!(
            "{:<22} {:>7} {:>9} {:>9} {:>9.3}ms {:>9.3}ms {:>9.3}ms {:>9.3}ms {:>6} {:>8.2} {:>9.3}",
            r.name,
            r.unknowns,
            r.nnz.0,
            r.nnz.1,
            r.per_iteration[0] * 1e3,
            r.per_iteration[1] * 1e3,
            r.per_iteration[2] * 1e3,
            r.per_iteration[3] * 1e3,
            r.steps,
            r.iterations_per_step,
            r.total
        );
    }
}

/// One row of the flexible-path benchmark: a quasi-static ramp of a flexible scene to full load
/// in `steps` communication steps, with the solver's work counters.
#[derive(Clone, Debug)]
pub struct PathBenchRow {
    /// Problem name.
    pub name: String,
    /// Free unknowns.
    pub unknowns: usize,
    /// Path increments (accepted and rejected), minimizer iterations, snaps.
    pub increments: usize,
    /// Minimizer iterations (directions computed).
    pub iterations: usize,
    /// Snaps counted along the ramp.
    pub snaps: usize,
    /// Work counters of the last repeat.
    pub counters: crate::solve::Counters,
    /// Median wall time of the ramp over the repeats (s), and that repeat's counters' times.
    pub total: f64,
}

/// The shipped Miura-ori unit (fmu/scenes/miura.toml), flexible, on an `n × n` mesh, with
/// `edit` applied, validated (a mesh out of range is an error, not a panic in the mesh builder).
fn flexible_miura(n: u32, edit: impl FnOnce(&mut crate::Scene)) -> Result<crate::Scene, String> {
    let mut sc = crate::Scene::from_toml_str(include_str!("../../fmu/scenes/miura.toml"))
        .map_err(|e| e.to_string())?;
    sc.simulation.fidelity = crate::scene::Fidelity::Flexible;
    sc.mesh.n = n;
    edit(&mut sc);
    sc.validate().map_err(|e| e.to_string())?;
    Ok(sc)
}

/// Times the quasi-static ramp of `scene` (flexible) to its full load in `steps` steps,
/// `repeats` times; the row of the median run.
pub fn path_bench(
    name: &str,
    scene: &crate::Scene,
    steps: usize,
    repeats: usize,
) -> Result<PathBenchRow, String> {
    use crate::flexible::FlexibleModel;
    use crate::simulation::Model;
    let law = crate::crease::CreaseLaw::default_law();
    let full = scene.actuators[0].full_load;
    let mut runs = Vec::new();
    for _ in 0..repeats.max(1) {
        let mut m = FlexibleModel::new(scene, law.clone()).map_err(|e| e.to_string())?;
        let c0 = m.counters();
        let t = Instant::now();
        let (mut increments, mut iterations) = (0, 0);
        for k in 1..=steps {
            m.step(&[full * k as f64 / steps as f64], 1.0)
                .map_err(|e| format!("{name}, step {k}: {e}"))?;
            increments += m.last_increments;
            iterations += m.last_iterations;
        }
        let total = t.elapsed().as_secs_f64();
        let c = m.counters().since(&c0);
        runs.push(PathBenchRow {
            name: name.into(),
            unknowns: m.state().q.len(),
            increments,
            iterations,
            snaps: m.snaps,
            counters: c,
            total,
        });
    }
    runs.sort_by(|a, b| a.total.partial_cmp(&b.total).unwrap());
    Ok(runs.swap_remove(runs.len() / 2))
}

/// The flexible-path benchmark: the Miura-ori ramp to 12.69 N in 20 steps on the given meshes
/// and the Z-fold 20×10 ramp to 1.46 N/mm in 20 steps, median of `repeats`; prints the table and
/// the fitted exponent of time against unknowns over the Miura-ori meshes.
///
/// With `sheet`: also the Miura-ori sheet of 3 × 3 units (fmu/scenes/miura_sheet.toml, 4 × 4
/// elements per facet) to its full load in 20 steps, and its time against the unit meshes' fit.
pub fn print_path_bench(
    meshes: &[u32],
    zfold: bool,
    sheet: bool,
    repeats: usize,
) -> Result<(), String> {
    let mut rows = Vec::new();
    for &n in meshes {
        let sc = flexible_miura(n, |_| {})?;
        rows.push(path_bench(&format!("miura {n}x{n}"), &sc, 20, repeats)?);
        print_path_rows(&rows[rows.len() - 1..], rows.len() == 1);
    }
    if zfold {
        let sc = super::zfold::scene(20, 10, 1.0);
        rows.push(path_bench("zfold 20x10", &sc, 20, repeats)?);
        print_path_rows(&rows[rows.len() - 1..], rows.len() == 1);
    }
    if sheet {
        let mut sc = crate::Scene::from_toml_str(include_str!("../../fmu/scenes/miura_sheet.toml"))
            .map_err(|e| e.to_string())?;
        sc.simulation.fidelity = crate::scene::Fidelity::Flexible;
        sc.mesh.n = 4;
        rows.push(path_bench("sheet 3x3 units, 4x4", &sc, 20, repeats)?);
        print_path_rows(&rows[rows.len() - 1..], rows.len() == 1);
    }
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.name.starts_with("miura"))
        .map(|r| ((r.unknowns as f64).ln(), r.total.ln()))
        .collect();
    if pts.len() >= 2 {
        let n = pts.len() as f64;
        let (mx, my) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
        let slope = sxy / sxx;
        println!(
            "\nfitted exponent of wall time against unknowns (Miura-ori meshes {meshes:?}): {slope:.2}"
        );
        if let Some(r) = rows.iter().find(|r| r.name.starts_with("sheet")) {
            let predicted = (my + slope * ((r.unknowns as f64).ln() - mx)).exp();
            println!(
                "sheet: {} unknowns in {:.2} s; the unit meshes' fit predicts {predicted:.2} s at that size (measured/predicted {:.2})",
                r.unknowns,
                r.total,
                r.total / predicted
            );
        }
    }
    Ok(())
}

fn print_path_rows(rows: &[PathBenchRow], header: bool) {
    if header {
        println!("| problem | unknowns | increments | iterations | snaps | tangents | factorizations | residuals | solves | assembly [s] | factorization [s] | solve [s] | residuals [s] | rest [s] | total [s] | floor [s] |");
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    }
    for r in rows {
        let c = &r.counters;
        let rest = r.total - c.assembly - c.factorization - c.solve - c.residual;
        // The floor: one tangent assembly and one factorization per increment.
        let per_tangent = c.assembly / c.tangents.max(1) as f64;
        let per_factor = c.factorization / c.factorizations.max(1) as f64;
        let floor = r.increments as f64 * (per_tangent + per_factor);
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            r.name,
            r.unknowns,
            r.increments,
            r.iterations,
            r.snaps,
            c.tangents,
            c.factorizations,
            c.residuals,
            c.solves,
            c.assembly,
            c.factorization,
            c.solve,
            c.residual,
            rest,
            r.total,
            floor
        );
    }
}

/// One row of the dynamics benchmark: a simulated interval with the integrator's work.
#[derive(Clone, Debug)]
pub struct DynBenchRow {
    pub name: String,
    pub unknowns: usize,
    /// Simulated time (s).
    pub simulated: f64,
    pub steps: crate::solve::dynamics::StepCounters,
    pub counters: crate::solve::Counters,
    /// Median wall time (s).
    pub total: f64,
    /// The accuracy measure of the row and its value.
    pub accuracy: (String, f64),
}

fn median_row(mut runs: Vec<DynBenchRow>) -> DynBenchRow {
    runs.sort_by(|a, b| a.total.partial_cmp(&b.total).unwrap());
    runs.swap_remove(runs.len() / 2)
}

/// The falling plate 8×8 for `t_end` s with the benchmark scene's settings (Exudyn's bending
/// measure, fixed 1 ms steps, [`super::falling_plate::scene_options`]), or with adaptive steps
/// at integrator tolerance 5e-5 (`adaptive`); accuracy: the largest distance of the corner
/// from the 0.5 ms reference over 0.25–0.5 s.
pub fn falling_plate_bench(t_end: f64, repeats: usize, adaptive: bool) -> DynBenchRow {
    use super::falling_plate as fp;
    let opts = if adaptive {
        fp::adaptive_options()
    } else {
        fp::scene_options()
    };
    let name = if adaptive {
        "falling plate 8x8, adaptive 5e-5"
    } else {
        "falling plate 8x8 (scene: 1 ms)"
    };
    let runs = (0..repeats.max(1))
        .map(|_| {
            let r = fp::run(8, crate::element::Curvature::StretchNormalized, opts, t_end);
            DynBenchRow {
                name: name.into(),
                unknowns: r.unknowns,
                simulated: t_end,
                steps: r.steps,
                counters: r.counters,
                total: r.seconds,
                accuracy: (
                    "corner vs 0.5 ms ref, 0.25-0.5 s [mm]".into(),
                    1e3 * r.max_deviation(&fp::reference(true), 0.25, 0.5),
                ),
            }
        })
        .collect();
    median_row(runs)
}

/// The Miura-ori slope F1 = 0 → 12.69 N in 10 s (density 1420 kg/m³, the scene's defaults),
/// stepped at 0.05 s with the slope sent as input derivative (a ramp inside each step), on an
/// `n × n` mesh; accuracy: ρ at 10 s (the quasi-static ρ at full load is 0.9775 on 4×4).
pub fn miura_slope_bench(n: u32, repeats: usize) -> Result<DynBenchRow, String> {
    use crate::flexible::FlexibleModel;
    use crate::simulation::Model;
    let sc = flexible_miura(n, |sc| sc.simulation.mode = crate::scene::Mode::Dynamic)?;
    let law = crate::crease::CreaseLaw::default_law();
    let (full, t_end, step): (f64, f64, f64) = (sc.actuators[0].full_load, 10.0, 0.05);
    let mut runs = Vec::new();
    for _ in 0..repeats.max(1) {
        let mut m = FlexibleModel::new(&sc, law.clone()).map_err(|e| e.to_string())?;
        let (s0, c0) = m.dynamic_counters().ok_or("not a dynamic model")?;
        let t = Instant::now();
        let k_end = (t_end / step).round() as usize;
        for k in 0..k_end {
            let f0 = full * (k as f64 * step) / t_end;
            m.step_ramp(&[f0], &[full / t_end], step)
                .map_err(|e| format!("miura {n}x{n}, step {k}: {e}"))?;
        }
        let total = t.elapsed().as_secs_f64();
        let (s, c) = m.dynamic_counters().ok_or("not a dynamic model")?;
        let (s, c) = (s.since(&s0), c.since(&c0));
        runs.push(DynBenchRow {
            name: format!("miura {n}x{n} slope"),
            unknowns: m.state().q.len(),
            simulated: t_end,
            steps: s,
            counters: c,
            total,
            accuracy: ("rho(10 s)".into(), m.outputs().rho),
        });
    }
    Ok(median_row(runs))
}

/// The dynamics benchmark table (`membrane bench --dynamics 4,8`): the falling plate 8×8 for
/// 1 s and the Miura-ori 10 s slope on the given meshes, median of `repeats`.
pub fn print_dynamics_bench(meshes: &[u32], repeats: usize) -> Result<(), String> {
    println!("| problem | unknowns | simulated [s] | time steps | rejected | Newton its | tangents | factorizations | residuals | assembly [s] | factorization [s] | solve [s] | residuals [s] | rest [s] | wall [s] | real-time factor | accuracy |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let print = |r: &DynBenchRow| {
        let c = &r.counters;
        let rest = r.total - c.assembly - c.factorization - c.solve - c.residual;
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {} = {:.4} |",
            r.name,
            r.unknowns,
            r.simulated,
            r.steps.steps,
            r.steps.rejected,
            r.steps.iterations,
            c.tangents,
            c.factorizations,
            c.residuals,
            c.assembly,
            c.factorization,
            c.solve,
            c.residual,
            rest,
            r.total,
            r.total / r.simulated,
            r.accuracy.0,
            r.accuracy.1
        );
    };
    print(&falling_plate_bench(1.0, repeats, false));
    print(&falling_plate_bench(1.0, repeats, true));
    for &n in meshes {
        print(&miura_slope_bench(n, repeats)?);
    }
    println!(
        "\nreal-time factor = wall / simulated (< 1: faster than real time); one core, release."
    );
    Ok(())
}

/// One row of the stepping benchmark: communication steps at a controller's rate.
#[derive(Clone, Debug)]
pub struct SteppingRow {
    pub name: String,
    pub unknowns: usize,
    /// Timed steps.
    pub steps: usize,
    /// Work counters over the timed steps (of the median repeat).
    pub counters: crate::solve::Counters,
    /// Newton iterations over the timed steps.
    pub iterations: usize,
    /// Median and largest wall time of one step over the timed steps of the median repeat (s).
    pub median_step: f64,
    pub max_step: f64,
    /// Wall time of the timed steps (s).
    pub total: f64,
    /// ρ at the end.
    pub rho: f64,
}

/// The flexible Miura-ori unit stepped at a controller's rate (the model behind the FMU, without
/// the FMI layer): F1 ramped from 0 to `f0` in steps of 0.05 N (not timed), then `steps` steps in
/// which F1 rises by `df` a step (the quasi-static model does not depend on the step's length).
/// `grading`: the scene's crease grading (None) or this one. Median of `repeats` runs by the
/// timed steps' total.
pub fn stepping_bench(
    n: u32,
    grading: Option<f64>,
    f0: f64,
    df: f64,
    steps: usize,
    repeats: usize,
) -> Result<SteppingRow, String> {
    use crate::flexible::FlexibleModel;
    use crate::simulation::Model;
    let sc = flexible_miura(n, |sc| {
        if let Some(p) = grading {
            sc.mesh.crease_grading = p;
        }
    })?;
    if steps == 0 {
        return Err("the stepping bench needs at least one timed step".into());
    }
    let law = crate::crease::CreaseLaw::default_law();
    let mut runs = Vec::new();
    for _ in 0..repeats.max(1) {
        let mut m = FlexibleModel::new(&sc, law.clone()).map_err(|e| e.to_string())?;
        let ramp = ((f0 / 0.05).round() as usize).max(1);
        for k in 1..=ramp {
            m.step(&[f0 * k as f64 / ramp as f64], 0.05)
                .map_err(|e| format!("ramp step {k}: {e}"))?;
        }
        let c0 = m.counters();
        let mut times = Vec::with_capacity(steps);
        let mut iterations = 0;
        let mut f = f0;
        for k in 1..=steps {
            f += df;
            let t = Instant::now();
            m.step(&[f], 1e-3)
                .map_err(|e| format!("timed step {k}: {e}"))?;
            times.push(t.elapsed().as_secs_f64());
            iterations += m.last_iterations;
        }
        let counters = m.counters().since(&c0);
        let total: f64 = times.iter().sum();
        let max_step = times.iter().copied().fold(0.0, f64::max);
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        runs.push(SteppingRow {
            name: format!(
                "miura {n}x{n}, grading {}",
                grading.unwrap_or(sc.mesh.crease_grading)
            ),
            unknowns: m.state().q.len(),
            steps,
            counters,
            iterations,
            median_step: times[times.len() / 2],
            max_step,
            total,
            rho: m.outputs().rho,
        });
    }
    runs.sort_by(|a, b| a.total.partial_cmp(&b.total).unwrap());
    Ok(runs.swap_remove(runs.len() / 2))
}

/// Prints the stepping benchmark on the given meshes, on the scene's graded meshes and on
/// uniform ones: per step the work counters and the wall time split by stage.
pub fn print_stepping_bench(meshes: &[u32], steps: usize, repeats: usize) -> Result<(), String> {
    println!("F1 from 0.5 N, {steps} steps, dF1 = 1 mN a step; per step: counts, and times in ms");
    println!("| problem | unknowns | iterations | tangents | factorizations | residuals | solves | assembly | factorization | solve | residuals | rest | median step | max step | rho at end |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &n in meshes {
        for grading in [None, Some(1.0)] {
            let r = stepping_bench(n, grading, 0.5, 1e-3, steps, repeats)?;
            let c = &r.counters;
            let k = r.steps as f64;
            let rest = r.total - c.assembly - c.factorization - c.solve - c.residual;
            println!(
                "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.6} |",
                r.name,
                r.unknowns,
                r.iterations as f64 / k,
                c.tangents as f64 / k,
                c.factorizations as f64 / k,
                c.residuals as f64 / k,
                c.solves as f64 / k,
                1e3 * c.assembly / k,
                1e3 * c.factorization / k,
                1e3 * c.solve / k,
                1e3 * c.residual / k,
                1e3 * rest / k,
                1e3 * r.median_step,
                1e3 * r.max_step,
                r.rho
            );
        }
    }
    Ok(())
}
