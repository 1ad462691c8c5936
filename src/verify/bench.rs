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

/// Prints the table.
pub fn print_bench(repeats: usize) {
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
