//! `membrane`: the command-line front end. Builds FMUs, runs scenes directly (without FMI), and
//! prints the rigid-model figures.

use clap::{Parser, Subcommand};
use membrane::crease::AnalyticLaw;
use membrane::fmi::{model_description::model_description, package::build_fmu};
use membrane::rigid::{jet::Jet, RigidModel};
use membrane::scene::{Fidelity, Mode, Scene};
use membrane::simulation::{self, Model};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "membrane",
    version,
    about = "Folded-membrane deployment simulator (ANCF plates + crease springs), FMI 2.0 co-simulation"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

// Parsed once per process: the size of the largest variant (`run`'s options) costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Cmd {
    /// Package scenes as FMUs (target/fmu/<name>.fmu).
    Fmu {
        /// Scene files (TOML), one FMU each.
        scenes: Vec<PathBuf>,
        /// The compiled FMU library (default: libmembrane.so next to this executable).
        #[arg(long)]
        lib: Option<PathBuf>,
        /// Directory of the FMUs.
        #[arg(long, default_value = "target/fmu")]
        out: PathBuf,
    },
    /// Print the modelDescription.xml of a scene.
    ModelDescription {
        /// Scene file (TOML).
        scene: PathBuf,
    },
    /// Write the default crease law CSV (the analytic law sampled).
    Law {
        /// CSV file to write (phi in deg, M in N·m/m).
        out: PathBuf,
    },
    /// Run a scene directly with a linear ramp of its input to full load; CSV to stdout.
    Run {
        /// Scene file (TOML, SI units; e.g. fmu/scenes/miura.toml).
        scene: PathBuf,
        /// Facet model (default: the scene's simulation.fidelity).
        #[arg(long, value_parser = ["rigid", "flexible"])]
        fidelity: Option<String>,
        /// Equilibrium per step or the equations of motion (default: the scene's).
        #[arg(long, value_parser = ["quasistatic", "dynamic"])]
        mode: Option<String>,
        /// Ramp duration (s).
        #[arg(long, default_value_t = 10.0)]
        time: f64,
        /// Communication step (s).
        #[arg(long, default_value_t = 0.01)]
        step: f64,
        /// Final input, in the actuator's unit: N (Miura-ori F1), N/m (Z-fold q), m
        /// (displacement control); default the actuator's full_load. Negative: --load=-1.
        #[arg(long)]
        load: Option<f64>,
        /// Mesh: elements per facet edge (Miura-ori), or "NXxNY" (Z-fold).
        #[arg(long)]
        mesh: Option<String>,
        /// Young's modulus override (Pa), e.g. for stiff-facet checks.
        #[arg(long)]
        young: Option<f64>,
        /// Flexible: grading exponent of the facet meshes towards the creases (1 = uniform).
        #[arg(long)]
        crease_grading: Option<f64>,
        /// Relative residual tolerance of the equilibrium solves (solver.tolerance).
        #[arg(long)]
        tolerance: Option<f64>,
        /// Flexible Miura-ori unit, quasi-static under force control: the symmetric half model
        /// (mesh.half_model). Each accepted state is checked for stability against
        /// antisymmetric perturbations; where that first fails, the load is printed on stderr
        /// (the whole unit leaves the symmetric branch there, and the rows after it are of the
        /// symmetric branch only).
        #[arg(long)]
        half_model: bool,
        /// Flexible: trace the equilibrium path under displacement control of the load pattern
        /// (through limit points of the input) until the input reaches --load; CSV per step.
        #[arg(long)]
        displacement: bool,
        /// Static plate scene (facets, edge supports, loads): load stepping λ = 0 → 1, node CSV
        /// (node, facet, reference and current positions) to stdout, the steps to stderr.
        #[arg(long = "static")]
        is_static: bool,
        /// Flexible dynamics: local position error per step × size (solver.integrator_tolerance).
        #[arg(long)]
        integrator_tolerance: Option<f64>,
        /// Fidelity from a tolerance on rho (simulation.rho_tolerance, dimensionless): the cheapest
        /// measured fidelity, mesh and grading whose rho error is within it replace the scene's
        /// (the choice is printed on stderr; after --fidelity, --mesh and --crease-grading)
        #[arg(long)]
        rho_tolerance: Option<f64>,
        /// Flexible dynamics: generalized-α spectral radius ρ∞ (solver.spectral_radius).
        #[arg(long)]
        spectral_radius: Option<f64>,
        /// Flexible dynamics: stiffness-proportional damping β_K (s) (solver.rayleigh_beta).
        #[arg(long)]
        rayleigh_beta: Option<f64>,
        /// Flexible dynamics: β_K on the facets' material stiffness at each step's start (strain
        /// rates only, zero on rigid motion) instead of the initial tangent
        /// (solver.material_damping).
        #[arg(long)]
        material_damping: bool,
        /// Flexible dynamics: fixed time step (s) instead of adaptive steps
        /// (solver.integrator_fixed_step).
        #[arg(long)]
        fixed_step: Option<f64>,
        /// Input history instead of the linear ramp: a CSV whose first two columns are t (s)
        /// and the input (e.g. the output of `membrane plan`), interpolated linearly (dynamic
        /// runs ramp it inside each step).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Flexible: times (s, comma-separated, on the output steps) at which to write the von
        /// Mises field (one row per element: its peak Gauss point) to --stress-dir/vm_t<t>.csv
        /// and print the peak and where it sits to stderr.
        #[arg(long, value_delimiter = ',')]
        stress_at: Vec<f64>,
        /// Directory of the --stress-at fields.
        #[arg(long, default_value = "target/stress")]
        stress_dir: PathBuf,
        /// Flexible: write the deformed facets and the creases as a ParaView time series to
        /// this directory (membrane.pvd and two .vtu files per frame: facets with displacement
        /// (m), von Mises stress (Pa, mid-surface and faces) and membrane strain; creases with
        /// the fold angle (deg) and moment (N·m/m)).
        #[arg(long)]
        vtk: Option<PathBuf>,
        /// With --vtk: a frame every this many output steps (and always the first and last).
        #[arg(long, default_value_t = 1)]
        vtk_every: usize,
        /// With --vtk: sample intervals per element edge, 1 to 16 (the ANCF field is cubic; 1
        /// draws the elements flat between their nodes).
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..=16))]
        vtk_subdivisions: u16,
    },
    /// Run the verification benchmarks (plates and shells); non-zero exit status when a case fails.
    Verify {
        /// Also the long mesh studies (32×32 plates, Morley's skew plate).
        #[arg(long)]
        full: bool,
        /// One JSON object per line instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Timing of assembly, factorization and solve per Newton iteration (release build).
    Bench {
        /// Repeats of each timing (the table prints their median).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Instead of the plate benchmarks: the flexible quasi-static paths (Miura-ori ramp on
        /// these meshes, comma-separated, and the Z-fold 20x10), with the solver's work counters,
        /// wall time split by stage, the floor and the fitted cost exponent.
        #[arg(long)]
        paths: Option<String>,
        /// With --paths: leave out the Z-fold.
        #[arg(long)]
        no_zfold: bool,
        /// With --paths: also the Miura-ori sheet of 3 x 3 units at 4 x 4 elements per facet
        /// (fmu/scenes/miura_sheet.toml) and its time against the unit meshes' fit.
        #[arg(long)]
        sheet: bool,
        /// Instead: the dynamics (falling plate 8x8 for 1 s, the Miura-ori 10 s slope on these
        /// meshes, comma-separated): time steps, rejected steps, Newton iterations,
        /// factorizations, the time split and the real-time factor.
        #[arg(long)]
        dynamics: Option<String>,
        /// Instead: communication steps of the flexible Miura-ori unit at a controller's rate
        /// (F1 from 0.5 N, 1 mN a step) on these meshes, comma-separated, graded and uniform:
        /// per step the solver's work counters and the wall time split by stage.
        #[arg(long)]
        stepping: Option<String>,
        /// With --stepping: timed steps per run.
        #[arg(long, default_value_t = 200)]
        steps: usize,
        /// Instead: long runs under a stationary load cycle through the FMU layer (10^5 rigid
        /// and 10^4 flexible 2x2 steps): time per step and resident memory over the first and
        /// the last window, and the drift of rho per cycle.
        #[arg(long)]
        long: bool,
        /// With --long: divide the step counts by this (a quick look).
        #[arg(long, default_value_t = 1)]
        long_scale: usize,
    },
    /// Plan the driving force: F(t) for a linear rise of rho from its initial value to --rho-end
    /// in --time seconds, from the quasi-static path (CSV in fmpy's input format to stdout).
    Plan {
        /// Scene file (TOML, SI units; e.g. fmu/scenes/miura.toml).
        scene: PathBuf,
        /// Facet model (default: the scene's simulation.fidelity).
        #[arg(long, value_parser = ["rigid", "flexible"])]
        fidelity: Option<String>,
        /// Duration of the linear rise (s).
        #[arg(long, default_value_t = 10.0)]
        time: f64,
        /// Deployment ratio at the end of the rise (1).
        #[arg(long, default_value_t = 0.997)]
        rho_end: f64,
        /// Samples of the plan.
        #[arg(long, default_value_t = 1000)]
        samples: usize,
        /// Quasi-static steps of the rigid path to the actuator's full load (the flexible path
        /// records every converged increment instead).
        #[arg(long, default_value_t = 2000)]
        path_steps: usize,
        /// Flexible: elements per facet edge (default: the scene's).
        #[arg(long)]
        mesh: Option<u32>,
        /// Flexible: grading exponent towards the creases (default: the scene's; 1 = uniform).
        #[arg(long)]
        crease_grading: Option<f64>,
        /// Also write the plan as a table FMU to this directory (DIR/<name>.fmu): no inputs;
        /// outputs the planned input (e.g. F1, N) and rho_ref at t - shift_time (parameter, s),
        /// to connect to the structure FMU's input in a co-simulation master.
        #[arg(long, value_name = "DIR")]
        fmu: Option<PathBuf>,
        /// With --fmu: the FMU's model name (default: the scene's name + "Plan").
        #[arg(long, requires = "fmu")]
        name: Option<String>,
        /// With --fmu: the compiled FMU library (default: libmembrane.so next to this executable).
        #[arg(long, requires = "fmu")]
        lib: Option<PathBuf>,
    },
    /// Mesh study of the flexible quasi-static path (Fig. 12): for each mesh every converged
    /// increment to DIR/flexible_<n>x<n>.csv and the fold angle along every crease at the ends of the load steps to DIR/profile_<n>x<n>.csv, the rigid path to DIR/rigid.csv, and the table of
    /// rho at the load factors 0.05, 0.1, 0.15, 0.5, 1 with wall time and iterations to stdout.
    Study {
        /// Scene file (TOML, SI units; e.g. fmu/scenes/miura.toml).
        scene: PathBuf,
        /// Elements per facet side, comma-separated.
        #[arg(long, default_value = "4,6,8,10", value_delimiter = ',')]
        meshes: Vec<usize>,
        /// Load steps of the ramp (their ends are recorded as well as every increment).
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// Directory of the CSV files.
        #[arg(long, default_value = "target/study/miura")]
        out: PathBuf,
        /// Grading exponent of the facet meshes towards the creases (1 = uniform).
        #[arg(long, default_value_t = 1.0)]
        crease_grading: f64,
    },
    /// The Z-fold's one-dimensional reference (each facet a long elastica strip under the edge
    /// load and the crease moment; `membrane::verify::zfold_strip`): phi (deg), d_e (m) and rho at
    /// the given loads (N/m; default the full load), as CSV.
    Strip {
        /// Scene file (TOML, SI units; e.g. fmu/scenes/miura.toml).
        scene: PathBuf,
        /// Edge loads q (N/m), comma-separated.
        #[arg(long, value_delimiter = ',')]
        loads: Vec<f64>,
    },
    /// Run the hard cases of numerical stability (creases near flat, limit points, steps,
    /// extreme parameters) and print the table: case, expected outcome, what happened, Newton
    /// iterations, wall time; non-zero exit status when a case fails.
    HardCases {
        /// Only the cases whose name contains this.
        #[arg(long)]
        filter: Option<String>,
    },
    /// Print the rigid model's reference figures (rest state, Eq. 37 force at given gamma1).
    Rigid {
        /// Scene file (TOML, SI units; e.g. fmu/scenes/miura.toml).
        scene: PathBuf,
        /// Sector angle γ1 of the deployed unit (deg) for the Eq. 37 force.
        #[arg(long, default_value_t = 4.14)]
        gamma1_deg: f64,
    },
    /// Write a scene's crease pattern as a FOLD file (flat pattern and the folded rest state, in
    /// metres) to stdout: Miura-ori units and sheets (at their rigid rest state) and pattern
    /// scenes; e.g. to view it in Origami Simulator or to start a new pattern.
    ExportFold {
        /// Scene file (TOML).
        scene: PathBuf,
    },
    /// Read a FOLD file and print what it holds (facets, creases, the folded form) and the
    /// scene's `[geometry]` table with the pattern inline (TOML) to stdout.
    ImportFold {
        /// FOLD file (JSON).
        file: PathBuf,
        /// Length unit of the file where its frame_unit says none: m, cm, mm, um, in.
        #[arg(long)]
        unit: Option<String>,
        /// The folded-form frame (index in file_frames); default the first.
        #[arg(long)]
        frame: Option<usize>,
    },
}

/// How a command failed, and its exit status: bad input or usage 2 (clap's own status for usage),
/// a solve that did not converge, found no stable equilibrium or failed its check 1.
enum Failure {
    Input(String),
    Solver(String),
}

impl From<String> for Failure {
    fn from(s: String) -> Self {
        Failure::Input(s)
    }
}

impl From<&str> for Failure {
    fn from(s: &str) -> Self {
        Failure::Input(s.to_string())
    }
}

/// A model that could not be built: a scene or law the model refuses is bad input, an initial
/// equilibrium that was not found is a solver failure.
fn build_failure(e: membrane::simulation::BuildError) -> Failure {
    match e {
        membrane::simulation::BuildError::Initial(_) => Failure::Solver(e.to_string()),
        _ => Failure::Input(e.to_string()),
    }
}

/// A bar on stderr for `n` steps, drawn only on a terminal (hidden in pipes and CI).
fn progress(n: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(n);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, about {eta} to go)",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(what.to_string());
    bar
}

/// A bench's comma-separated mesh sizes (`--paths 4,8`).
fn mesh_list(meshes: &str) -> Result<Vec<u32>, String> {
    meshes
        .split(',')
        .map(|m| m.trim().parse().map_err(|_| format!("bad mesh {m:?}")))
        .collect()
}

/// A spinner on stderr with the elapsed time, for a long stage that reports nothing as it goes;
/// drawn only on a terminal.
fn spinner(what: &str) -> indicatif::ProgressBar {
    let s = indicatif::ProgressBar::new_spinner();
    s.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .expect("a valid template"),
    );
    s.set_message(what.to_string());
    s.enable_steady_tick(std::time::Duration::from_millis(200));
    s
}

/// The units of a scene's input and of its actuator load, for CSV column names (`N`, `N_per_m`,
/// `m`), from the variable table: the input's own unit, and that of the force output where the
/// input is a displacement.
fn input_units(sc: &Scene) -> (String, String) {
    use membrane::fmi::variables::{table, Binding, OutputKey};
    let vars = table(sc);
    let unit = |b: Binding| {
        vars.iter()
            .find(|v| v.binding == b)
            .and_then(|v| v.unit)
            .map(|u| u.replace('/', "_per_"))
    };
    let input = unit(Binding::Input(0)).unwrap_or_else(|| "1".into());
    let load = unit(Binding::Output(OutputKey::Force(0))).unwrap_or_else(|| input.clone());
    (input, load)
}

/// A scene of a structure; a plan scene (a table source, `[plan]`) is refused: the commands
/// that take this simulate or export the structure.
fn load_scene(p: &Path) -> Result<Scene, String> {
    let sc = load_any_scene(p)?;
    if sc.plan.is_some() {
        return Err(format!(
            "{}: a plan scene ([plan], a table source for a plan FMU) has no structure to simulate: give the scene the plan was made for",
            p.display()
        ));
    }
    Ok(sc)
}

/// A scene of a structure or a plan (what `model-description` and `fmu` package).
fn load_any_scene(p: &Path) -> Result<Scene, String> {
    Scene::from_file(p).map_err(|e| e.to_string())
}

fn default_lib() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let dir = exe.parent().ok_or("no executable directory")?;
    Ok(dir.join("libmembrane.so"))
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.cmd {
        Cmd::Fmu { scenes, lib, out } => {
            let lib = match lib {
                Some(l) => l,
                None => default_lib()?,
            };
            for s in scenes {
                let p = build_fmu(&s, &lib, &out)?;
                println!("{}", p.display());
            }
        }
        Cmd::Verify { full, json } => {
            use membrane::problem::EdgeSupport;
            use membrane::verify;
            let meshes: &[usize] = if full {
                &[2, 4, 8, 16, 32]
            } else {
                &[2, 4, 8, 16]
            };
            let spin = spinner("verify: the benchmark cases");
            let mut rows = Vec::new();
            rows.extend(verify::kirchhoff::cases(
                EdgeSupport::SimplySupported,
                meshes,
            ));
            rows.extend(verify::kirchhoff::cases(EdgeSupport::Clamped, meshes));
            rows.extend(verify::strip::cases().0);
            rows.extend(verify::skew::cases(if full {
                &[4, 8, 16, 32]
            } else {
                &[]
            }));
            rows.extend(verify::vibration::cases(16));
            rows.extend(verify::crease::cases());
            rows.extend(verify::zfold::cases());
            rows.extend(verify::falling_plate::cases());
            spin.finish_and_clear();
            if full && !json {
                let meshes = [
                    (8, 10),
                    (10, 10),
                    (12, 10),
                    (16, 10),
                    (20, 10),
                    (10, 12),
                    (10, 20),
                ];
                println!(
                    "Z-fold mesh study at q = 1460 N/m (20 load steps); rigid phi = {:.3} deg",
                    verify::zfold::rigid_phi(1460.0).to_degrees()
                );
                println!(
                    "{:>6} {:>10} {:>10} {:>10} {:>10} {:>12} {:>8} {:>8}",
                    "mesh", "phi[deg]", "min", "max", "d_e[mm]", "balance err", "iters", "time[s]"
                );
                let spin = spinner("verify --full: the Z-fold mesh study");
                let study = verify::zfold::mesh_study(&meshes, 20);
                spin.finish_and_clear();
                for r in &study {
                    let s = &r.last;
                    println!(
                        "{:>6} {:>10.4} {:>10.4} {:>10.4} {:>10.5} {:>12.2e} {:>8} {:>8.2}",
                        format!("{}x{}", r.mesh.0, r.mesh.1),
                        s.phi_mean.to_degrees(),
                        s.phi_min.to_degrees(),
                        s.phi_max.to_degrees(),
                        s.d_e * 1e3,
                        r.worst_balance,
                        r.iterations,
                        r.seconds
                    );
                    if let Some(f) = &r.failure {
                        println!(
                            "       stopped short of full load (last row at q = {}): {f}",
                            s.q
                        );
                    }
                }
                if let Some(r) = study.iter().find(|r| r.mesh == (20, 10)) {
                    println!("Z-fold 20x10 path: q [N/mm], phi mean/min/max [deg], d_e [mm], balance error");
                    for s in &r.path {
                        println!(
                            "{:>8.3} {:>9.4} {:>9.4} {:>9.4} {:>9.5} {:>10.2e}",
                            s.q / 1e3,
                            s.phi_mean.to_degrees(),
                            s.phi_min.to_degrees(),
                            s.phi_max.to_degrees(),
                            s.d_e * 1e3,
                            (s.moment - s.lever_moment).abs() / s.lever_moment.abs()
                        );
                    }
                }
                let phi = |m: (u32, u32)| {
                    study
                        .iter()
                        .find(|r| r.mesh == m)
                        .map(|r| r.last.phi_mean)
                        .unwrap()
                };
                let d = (phi((16, 10)) - phi((20, 10))).abs() / phi((20, 10));
                println!(
                    "relative difference of phi, 16x10 vs 20x10: {:.2}% (paper: 0.6%)",
                    100.0 * d
                );
                // The same meshes graded towards the crease (node fractions t^2.5 from it).
                let spin = spinner("verify --full: the graded Z-fold meshes");
                let graded =
                    verify::zfold::mesh_study_graded(&[(10, 10), (16, 10), (20, 10)], 2.5, 20);
                spin.finish_and_clear();
                println!("Z-fold meshes graded towards the crease (crease_grading = 2.5):");
                for r in &graded {
                    println!(
                        "{:>6} {:>10.4} {:>10.4} {:>10.4} {:>10.5} {:>12.2e} {:>8} {:>8.2}{}",
                        format!("{}x{}", r.mesh.0, r.mesh.1),
                        r.last.phi_mean.to_degrees(),
                        r.last.phi_min.to_degrees(),
                        r.last.phi_max.to_degrees(),
                        r.last.d_e * 1e3,
                        r.worst_balance,
                        r.iterations,
                        r.seconds,
                        r.failure
                            .as_ref()
                            .map_or(String::new(), |f| format!(" (stopped: {f})"))
                    );
                }
                if let [_, a, b] = &graded[..] {
                    println!(
                        "relative difference of phi, graded 16x10 vs 20x10: {:.2}%",
                        100.0 * (a.last.phi_mean - b.last.phi_mean).abs() / b.last.phi_mean
                    );
                }
            }
            if json {
                for r in &rows {
                    println!(
                        "{}",
                        serde_json::json!({
                            "case": r.case, "reference": r.reference, "result": r.result,
                            "error": r.error, "tolerance": r.tolerance, "pass": r.pass,
                            "mesh": r.mesh, "seconds": r.seconds,
                        })
                    );
                }
            } else {
                verify::print_table(&rows);
            }
            let failed = rows.iter().filter(|r| !r.pass).count();
            if failed > 0 {
                return Err(Failure::Solver(format!(
                    "{failed} of {} cases failed",
                    rows.len()
                )));
            }
        }
        Cmd::Plan {
            scene,
            fidelity,
            time,
            rho_end,
            samples,
            path_steps,
            mesh,
            crease_grading,
            fmu,
            name,
            lib,
        } => {
            let mut sc = load_scene(&scene)?;
            if let Some(p) = crease_grading {
                sc.mesh.crease_grading = p;
            }
            if let Some(f) = fidelity {
                sc.simulation.fidelity = if f == "rigid" {
                    Fidelity::Rigid
                } else {
                    Fidelity::Flexible
                };
            }
            sc.simulation.mode = Mode::Quasistatic;
            if let Some(n) = mesh {
                sc.mesh.n = n;
            }
            let dir = scene.parent().unwrap_or(Path::new("."));
            let path = if sc.simulation.fidelity == Fidelity::Flexible {
                // Every converged increment of the flexible path (adaptive, finer than any
                // fixed step where the path is steep) and 200 output steps: the solver's
                // increments are sized by its convergence, the plan needs the path sampled
                // finely where it is flat too.
                let law = membrane::crease::CreaseLaw::from_csv_file(&sc.crease_law_path(dir))
                    .map_err(|e| e.to_string())?;
                let run =
                    membrane::verify::miura::flexible_path(&sc, &law, sc.mesh.n as usize, 200)
                        .map_err(Failure::Solver)?;
                membrane::plan::Path {
                    points: run
                        .points
                        .iter()
                        .map(|p| (p.input, p.outputs.rho))
                        .collect(),
                }
            } else {
                let mut model = simulation::build(&sc, dir).map_err(build_failure)?;
                membrane::plan::quasi_static_path(
                    model.as_mut(),
                    sc.actuators[0].full_load,
                    path_steps,
                )
                .map_err(|e| Failure::Solver(e.to_string()))?
            };
            let plan = path.plan(rho_end, time, samples).map_err(Failure::Solver)?;
            if let Some(out) = fmu {
                let source = match sc.simulation.fidelity {
                    Fidelity::Rigid => format!("quasi-static path of the rigid model, {path_steps} steps"),
                    Fidelity::Flexible => format!(
                        "quasi-static path of the flexible model, mesh {n} x {n}, crease grading p = {p}",
                        n = sc.mesh.n,
                        p = sc.mesh.crease_grading
                    ),
                };
                let name = name.unwrap_or_else(|| format!("{}Plan", sc.name));
                if name == sc.name {
                    return Err(Failure::Input(format!(
                        "--name {name}: the plan FMU would replace the structure's FMU of the same name"
                    )));
                }
                let rho0 = path.points.first().map_or(0.0, |p| p.1);
                let plan_sc = membrane::plan::plan_scene(&sc, &name, &plan, rho0, rho_end, &source);
                let lib = match lib {
                    Some(l) => l,
                    None => default_lib()?,
                };
                let p = membrane::fmi::package::build_scene_fmu(&plan_sc, dir, &lib, &out)
                    .map_err(Failure::Input)?;
                eprintln!("plan FMU: {}", p.display());
            }
            print!("{}", membrane::plan::to_csv(&plan, &sc.actuators[0].name));
        }
        Cmd::Bench {
            long: true,
            long_scale,
            ..
        } => {
            let spin = spinner("bench --long");
            let r = membrane::verify::longrun::print_long_runs(
                &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fmu/scenes"),
                long_scale,
            );
            spin.finish_and_clear();
            r.map_err(Failure::Solver)?
        }
        Cmd::Bench {
            repeats,
            stepping: Some(meshes),
            steps,
            ..
        } => {
            let meshes = mesh_list(&meshes)?;
            let spin = spinner("bench --stepping");
            let r = membrane::verify::bench::print_stepping_bench(&meshes, steps, repeats);
            spin.finish_and_clear();
            r.map_err(Failure::Solver)?
        }
        Cmd::Bench {
            repeats,
            dynamics: Some(meshes),
            ..
        } => {
            let meshes: Vec<u32> = meshes
                .split(',')
                .filter(|m| !m.trim().is_empty())
                .map(|m| m.trim().parse().map_err(|_| format!("bad mesh {m:?}")))
                .collect::<Result<_, String>>()?;
            let spin = spinner("bench --dynamics");
            let r = membrane::verify::bench::print_dynamics_bench(&meshes, repeats);
            spin.finish_and_clear();
            r.map_err(Failure::Solver)?
        }
        Cmd::Bench {
            repeats,
            paths: None,
            ..
        } => {
            let spin = spinner("bench");
            membrane::verify::bench::print_bench(repeats);
            spin.finish_and_clear();
        }
        Cmd::Bench {
            repeats,
            paths: Some(meshes),
            no_zfold,
            sheet,
            ..
        } => {
            let meshes = mesh_list(&meshes)?;
            let spin = spinner("bench --paths");
            let r = membrane::verify::bench::print_path_bench(&meshes, !no_zfold, sheet, repeats);
            spin.finish_and_clear();
            r.map_err(Failure::Solver)?
        }
        Cmd::ModelDescription { scene } => {
            print!("{}", model_description(&load_any_scene(&scene)?))
        }
        Cmd::Law { out } => {
            std::fs::write(&out, AnalyticLaw::default().to_csv()).map_err(|e| e.to_string())?
        }
        Cmd::Run {
            scene,
            fidelity,
            mode,
            time,
            step,
            load,
            mesh,
            young,
            crease_grading,
            tolerance,
            half_model,
            is_static,
            displacement,
            integrator_tolerance,
            rho_tolerance,
            spectral_radius,
            rayleigh_beta,
            material_damping,
            fixed_step,
            input,
            stress_at,
            stress_dir,
            vtk,
            vtk_every,
            vtk_subdivisions,
        } => {
            if is_static || is_plate_scene(&scene) {
                return match mode.as_deref() {
                    Some("dynamic") if is_static => {
                        Err("--static and --mode dynamic exclude each other".into())
                    }
                    Some("dynamic") => run_plate_dynamic(
                        &scene,
                        time,
                        step,
                        integrator_tolerance,
                        spectral_radius,
                        fixed_step,
                    ),
                    _ => run_static(&scene),
                };
            }
            let mut sc = load_scene(&scene)?;
            // Settings asked for by name, which a tolerance must not replace silently.
            let explicit: Vec<&str> = [
                ("--fidelity", fidelity.is_some()),
                ("--mesh", mesh.is_some()),
                ("--crease-grading", crease_grading.is_some()),
            ]
            .iter()
            .filter(|(_, given)| *given)
            .map(|(flag, _)| *flag)
            .collect();
            if rho_tolerance.is_some() && !explicit.is_empty() {
                return Err(Failure::Input(format!(
                    "--rho-tolerance chooses the fidelity, mesh and grading: it excludes {}",
                    explicit.join(", ")
                )));
            }
            if let Some(m) = mesh {
                let parts: Vec<u32> = m
                    .split('x')
                    .map(|p| p.parse().map_err(|_| format!("bad mesh {m:?}")))
                    .collect::<Result<_, _>>()?;
                match parts.as_slice() {
                    [n] => sc.mesh.n = *n,
                    [nx, ny] => {
                        sc.mesh.nx = *nx;
                        sc.mesh.ny = *ny
                    }
                    _ => return Err(format!("bad mesh {m:?}").into()),
                }
            }
            if let Some(e) = young {
                sc.material.young = e;
            }
            if let Some(p) = crease_grading {
                sc.mesh.crease_grading = p;
            }
            if let Some(t) = tolerance {
                sc.solver.tolerance = t;
            }
            if half_model {
                sc.mesh.half_model = true;
            }
            if let Some(t) = integrator_tolerance {
                sc.solver.integrator_tolerance = t;
            }
            if let Some(r) = spectral_radius {
                sc.solver.spectral_radius = r;
            }
            if let Some(b) = rayleigh_beta {
                sc.solver.rayleigh_beta = b;
            }
            if material_damping {
                sc.solver.material_damping = true;
            }
            if let Some(h) = fixed_step {
                sc.solver.integrator_fixed_step = h;
            }
            if let Some(f) = fidelity {
                sc.simulation.fidelity = if f == "rigid" {
                    Fidelity::Rigid
                } else {
                    Fidelity::Flexible
                };
            }
            if let Some(m) = mode {
                sc.simulation.mode = if m == "dynamic" {
                    Mode::Dynamic
                } else {
                    Mode::Quasistatic
                };
            }
            if let Some(t) = rho_tolerance {
                sc.simulation.rho_tolerance = t;
            }
            sc.validate().map_err(|e| Failure::Input(e.to_string()))?;
            let tol = sc.simulation.rho_tolerance;
            let sc = if tol > 0.0 && (displacement || !explicit.is_empty()) {
                // The scene's tolerance gives way to settings asked for by name, and the measured
                // data are of force-controlled ramps.
                let why = if displacement {
                    "the measured data are of force-controlled ramps, not of --displacement"
                        .to_string()
                } else {
                    format!("{} given", explicit.join(", "))
                };
                eprintln!(
                    "membrane: warning: rho_tolerance = {tol} is not applied ({why}); fidelity and mesh are kept as set"
                );
                sc
            } else {
                let (chosen, note) = membrane::simulation::fidelity::apply(&sc);
                if let Some((warn, msg)) = note {
                    eprintln!("membrane: {}{msg}", if warn { "warning: " } else { "" });
                }
                chosen
            };
            let full = load.unwrap_or(sc.actuators[0].full_load);
            let dir = scene.parent().unwrap_or(Path::new("."));
            if displacement {
                let law = membrane::crease::CreaseLaw::from_csv_file(&sc.crease_law_path(dir))
                    .map_err(|e| e.to_string())?;
                let mut m =
                    membrane::flexible::FlexibleModel::new(&sc, law).map_err(build_failure)?;
                let (u_in, u_load) = input_units(&sc);
                let th: Vec<String> = (1..=sc.geometry.n_creases())
                    .map(|i| format!("theta{i}_deg"))
                    .collect();
                // U is work-conjugate to the input: m for a force, m² for a line load.
                let u_unit = if u_in == "N_per_m" { "m2" } else { "m" };
                println!("U_{u_unit},input_{u_load},rho,d_e_m,{}", th.join(","));
                let du = m.default_du() * step;
                let r = m.trace_displacement(full, f64::INFINITY, du, |m, u, f| {
                    let o = m.outputs();
                    let th: Vec<String> = o
                        .theta
                        .iter()
                        .map(|x| format!("{:.6}", x.to_degrees()))
                        .collect();
                    println!("{u:e},{f:e},{:.9},{:.6e},{}", o.rho, o.d_e, th.join(","));
                });
                return r.map_err(|e| Failure::Solver(e.to_string()));
            }
            let mut model = simulation::build(&sc, dir).map_err(build_failure)?;
            if let Some(n) = model.build_note() {
                eprintln!("membrane: warning: {n}");
            }
            let n = (time / step).round() as usize;
            let o = model.outputs();
            let head: Vec<String> = (1..=o.theta.len())
                .map(|i| format!("theta{i}_deg"))
                .collect();
            let (u_in, u_load) = input_units(&sc);
            println!(
                "t_s,input_{u_in},load_{u_load},rho,d_e_m,{},E_crease_J,E_kinetic_J,E_dissipated_J,W_ext_J,E_strain_J,E_damping_J,E_num_J,sigma_vm_max_Pa",
                head.join(",")
            );
            let print = |t: f64, f: f64, m: &dyn Model| {
                let o = m.outputs();
                let th: Vec<String> = o
                    .theta
                    .iter()
                    .map(|x| format!("{:e}", x.to_degrees()))
                    .collect();
                // Full precision: tests compare these rows with the FMU.
                println!(
                    "{t:.4},{f:e},{:e},{:e},{:e},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                    o.actuator_force.first().copied().unwrap_or(f),
                    o.rho,
                    o.d_e,
                    th.join(","),
                    o.e_crease,
                    o.e_kinetic,
                    o.e_dissipated,
                    o.w_ext,
                    o.e_strain,
                    o.e_damping,
                    o.e_num,
                    o.sigma_vm_max
                );
            };
            print(0.0, 0.0, model.as_ref());
            let mut series = match &vtk {
                Some(d) => {
                    if model.surface_field(1).is_none() {
                        return Err(
                            "--vtk needs a flexible model (rigid panels have no field)".into()
                        );
                    }
                    Some(
                        membrane::vtk::Series::new(d, "membrane")
                            .map_err(|e| format!("{}: {e}", d.display()))?,
                    )
                }
                None => None,
            };
            let mut frame = |m: &dyn Model, t: f64| -> Result<(), String> {
                if let (Some(s), Some(f)) = (
                    series.as_mut(),
                    m.surface_field(usize::from(vtk_subdivisions)),
                ) {
                    s.add(&f, t).map_err(|e| format!("--vtk: {e}"))?;
                }
                Ok(())
            };
            frame(model.as_ref(), 0.0)?;
            // Quasi-static: the equilibrium at each step's end load. Dynamic: the slope
            // F = full·t/time ramped inside each step (input derivatives).
            let dynamic = sc.simulation.mode == Mode::Dynamic;
            let history = match &input {
                Some(p) => Some(read_history(p)?),
                None => None,
            };
            let at = |k: usize| match &history {
                Some(h) => interpolate(h, k as f64 * step),
                None => full * (k as f64 / n as f64),
            };
            // Several actuators: each follows the first's history scaled by its full load.
            let f_ref = sc.actuators[0].full_load;
            let ratios: Vec<f64> = sc
                .actuators
                .iter()
                .map(|a| {
                    if f_ref != 0.0 {
                        a.full_load / f_ref
                    } else {
                        1.0
                    }
                })
                .collect();
            let all = |f: f64| -> Vec<f64> { ratios.iter().map(|r| r * f).collect() };
            let wall = std::time::Instant::now();
            let bar = progress(n as u64, "run");
            for k in 1..=n {
                let f = at(k);
                let res = if dynamic {
                    let f0 = at(k - 1);
                    model.step_ramp(&all(f0), &all((f - f0) / step), step)
                } else {
                    model.step(&all(f), step)
                };
                res.map_err(|e| {
                    bar.abandon();
                    Failure::Solver(format!("t = {}: {e}", k as f64 * step))
                })?;
                print(k as f64 * step, f, model.as_ref());
                for (at, unstable) in model.step_work().symmetry_events {
                    bar.suspend(|| {
                        if unstable {
                            eprintln!(
                                "membrane: warning: t = {}: the half model's state at input {at:.6e} is unstable against antisymmetric perturbations: the whole unit leaves the symmetric branch there, and the rows are of the symmetric branch only until it is stable again",
                                k as f64 * step
                            )
                        } else {
                            eprintln!(
                                "membrane: t = {}: the half model's state at input {at:.6e} is stable against antisymmetric perturbations again",
                                k as f64 * step
                            )
                        }
                    });
                }
                bar.set_position(k as u64);
                if !bar.is_hidden() {
                    // Outputs again only where the bar is drawn (a terminal).
                    bar.set_message(format!(
                        "t = {:.3} s, rho = {:.4}",
                        k as f64 * step,
                        model.outputs().rho
                    ));
                }
                let t = k as f64 * step;
                if k % vtk_every.max(1) == 0 || k == n {
                    frame(model.as_ref(), t)?;
                }
                if stress_at.iter().any(|&ts| (ts - t).abs() < 0.25 * step) {
                    write_stress_field(model.as_ref(), t, &stress_dir)?;
                }
            }
            bar.finish_and_clear();
            eprintln!("wall time {:.3} s", wall.elapsed().as_secs_f64());
            if let Some(r) = model.work_report() {
                eprintln!("{r}");
            }
        }
        Cmd::Study {
            scene,
            meshes,
            steps,
            out,
            crease_grading,
        } => {
            let mut sc = load_scene(&scene)?;
            sc.mesh.crease_grading = crease_grading;
            sc.validate().map_err(|e| e.to_string())?;
            study(&sc, &scene, &meshes, steps, &out)?
        }
        Cmd::Strip { scene, loads } => {
            let sc = load_scene(&scene)?;
            let dir = scene.parent().unwrap_or(Path::new("."));
            let law = membrane::crease::CreaseLaw::from_csv_file(&sc.crease_law_path(dir))
                .map_err(|e| e.to_string())?;
            let membrane::scene::Geometry::Zfold { facet_length, .. } = sc.geometry else {
                return Err("the strip reference is for Z-fold scenes".into());
            };
            let strip = membrane::verify::zfold_strip::Strip {
                length: facet_length,
                young: sc.material.young,
                nu: sc.material.nu,
                h: sc.material.h,
                extensible: true,
            };
            let loads = if loads.is_empty() {
                vec![sc.actuators[0].full_load]
            } else {
                loads
            };
            println!("q_N_per_m,phi_deg,d_e_m,rho,layer_width_m");
            for q in loads {
                let s = strip
                    .solve_long(&law, q)
                    .ok_or_else(|| Failure::Solver(format!("no strip equilibrium at q = {q}")))?;
                println!(
                    "{q},{:.9},{:.9e},{:.9},{:.6e}",
                    s.phi.to_degrees(),
                    s.d_e,
                    s.rho,
                    (strip.bending_stiffness() / q).sqrt()
                );
            }
        }
        Cmd::HardCases { filter } => hard_cases(filter.as_deref()).map_err(Failure::Solver)?,
        Cmd::ExportFold { scene } => {
            let sc = load_scene(&scene)?;
            let pattern = match &sc.geometry {
                membrane::scene::Geometry::Pattern { .. } => sc.geometry.pattern().unwrap(),
                membrane::scene::Geometry::MiuraUnit {
                    crease_length,
                    sector_angle_deg,
                    ..
                }
                | membrane::scene::Geometry::MiuraSheet {
                    crease_length,
                    sector_angle_deg,
                    ..
                } => {
                    let dir = scene.parent().unwrap_or(Path::new("."));
                    let law = membrane::crease::CreaseLaw::from_csv_file(&sc.crease_law_path(dir))
                        .map_err(|e| e.to_string())?;
                    let mut rigid = sc.clone();
                    rigid.simulation.fidelity = membrane::scene::Fidelity::Rigid;
                    let q = RigidModel::new(&rigid, law)
                        .map_err(|e| e.to_string())?
                        .rest_coordinate();
                    let units = match sc.geometry {
                        membrane::scene::Geometry::MiuraSheet { units, .. } => {
                            [units[0] as usize, units[1] as usize]
                        }
                        _ => [1, 1],
                    };
                    membrane::rigid::sheet::sheet_pattern(
                        &membrane::rigid::MiuraUnit::new(
                            *crease_length,
                            sector_angle_deg.to_radians(),
                        ),
                        q,
                        units,
                    )
                }
                membrane::scene::Geometry::Zfold { .. } => {
                    return Err(Failure::Input(
                        "the Z-fold is not a pattern scene yet: no FOLD export".into(),
                    ))
                }
            };
            println!(
                "{}",
                membrane::pattern::fold::export(&pattern, &sc.description)
            );
        }
        Cmd::ImportFold { file, unit, frame } => {
            let text = std::fs::read_to_string(&file)
                .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
            let (p, r) = membrane::pattern::fold::import(&text, unit.as_deref(), frame)
                .map_err(|e| Failure::Input(e.to_string()))?;
            let checked = p.check().map_err(|e| Failure::Input(e.to_string()))?;
            eprintln!(
                "{}: {} faces -> {} facets ({} triangle pairs merged across F edges), {} creases ({} M, {} V), folded form {}, {} m per file unit; flat area {:.6e} m2, largest facet side {:.6e} m{}",
                file.display(),
                r.faces,
                r.facets,
                r.merged,
                r.mountains + r.valleys,
                r.mountains,
                r.valleys,
                r.frame.map_or("folded rigidly from edges_foldAngle".to_string(), |k| format!("file_frames[{k}]")),
                r.metres_per_unit,
                checked.flat_area(),
                checked.largest_side(),
                r.fold_angle_gap_deg
                    .map(|g| format!("; the folded form's angles are within {g:.3e} deg of edges_foldAngle"))
                    .unwrap_or_default()
            );
            let geometry = membrane::scene::Geometry::from_pattern(&p);
            #[derive(serde::Serialize)]
            struct G {
                geometry: membrane::scene::Geometry,
            }
            print!(
                "{}",
                toml::to_string(&G { geometry }).map_err(|e| e.to_string())?
            );
        }
        Cmd::Rigid { scene, gamma1_deg } => {
            let sc = load_scene(&scene)?;
            let dir = scene.parent().unwrap_or(Path::new("."));
            let law = membrane::crease::CreaseLaw::from_csv_file(&sc.crease_law_path(dir))
                .map_err(|e| e.to_string())?;
            let model = RigidModel::new(&sc, law.clone()).map_err(|e| e.to_string())?;
            let q = model.rest_coordinate();
            let pose = model.sys.mech.pose(Jet::constant(q));
            let th: Vec<String> = pose
                .crease_angles
                .iter()
                .map(|t| format!("{:.4}", t.v.to_degrees()))
                .collect();
            println!(
                "rest state: coordinate {:.6} deg ({q:.17e} rad), crease angles [{}] deg",
                q.to_degrees(),
                th.join(", ")
            );
            let o = model.outputs();
            println!("rest rho = {:.6}, d_e = {:.6e} m", o.rho, o.d_e);
            if let membrane::scene::Geometry::MiuraUnit {
                crease_length,
                sector_angle_deg,
                ..
            } = sc.geometry
            {
                let g0 = sector_angle_deg.to_radians();
                let g1 = gamma1_deg.to_radians();
                // Eq. 20 then Eq. 19: gamma1 -> gamma2 -> theta1.
                let g2 = (-g0.cos() / g1.cos()).acos();
                let theta1 = 2.0 * (g2.sin() / g0.sin()).asin();
                let f = model.sys.equilibrium_load(theta1).unwrap_or(f64::NAN);
                let mech = membrane::rigid::MiuraUnit::new(crease_length, g0);
                let f37 = mech.eq37_force(theta1, |t| crease_length * law.moment_theta(t).0);
                let pose = model.sys.mech.pose(Jet::constant(theta1));
                let rho = g1.cos() * (theta1 / 2.0).sin();
                println!(
                    "gamma1 = {gamma1_deg} deg: theta1 = {:.4} deg, theta2 = {:.4} deg, rho = {:.5}, F1 (virtual work) = {:.4} N, F1 (Eq. 37) = {:.4} N",
                    theta1.to_degrees(),
                    pose.crease_angles[1].v.to_degrees(),
                    rho,
                    f,
                    f37
                );
            }
        }
    }
    Ok(())
}

/// `membrane run SCENE --static`.
fn study(
    sc: &Scene,
    scene: &Path,
    meshes: &[usize],
    steps: usize,
    out: &Path,
) -> Result<(), String> {
    use membrane::verify::miura;
    let sc = sc.clone();
    let dir = scene.parent().unwrap_or(Path::new("."));
    let law = membrane::crease::CreaseLaw::from_csv_file(&sc.crease_law_path(dir))
        .map_err(|e| e.to_string())?;
    let full = sc.actuators[0].full_load;
    std::fs::create_dir_all(out).map_err(|e| e.to_string())?;
    let factors = [0.05, 0.1, 0.15, 0.5, 1.0];
    // The rigid path is cheap: 20 times finer steps (the factors of the table are among them).
    let rigid = miura::rigid_path(&sc, &law, 20 * steps)?;
    std::fs::write(out.join("rigid.csv"), miura::to_csv(&rigid, full))
        .map_err(|e| e.to_string())?;
    let at = |pts: &[miura::PathPoint], lf: f64| {
        pts.iter()
            .find(|p| (p.input / full - lf).abs() < 1e-9)
            .map(|p| p.outputs.rho)
    };
    let mut runs = Vec::new();
    let bar = progress(meshes.len() as u64, "study");
    for &n in meshes {
        bar.set_message(format!("mesh {n}x{n}"));
        bar.enable_steady_tick(std::time::Duration::from_millis(500));
        if bar.is_hidden() {
            eprintln!("mesh {n}x{n} ...");
        }
        let result = miura::flexible_path(&sc, &law, n, steps);
        bar.inc(1);
        match result {
            Ok(r) => {
                std::fs::write(
                    out.join(format!("flexible_{n}x{n}.csv")),
                    miura::to_csv(&r.points, full),
                )
                .map_err(|e| e.to_string())?;
                std::fs::write(
                    out.join(format!("profile_{n}x{n}.csv")),
                    miura::profiles_csv(&r, full),
                )
                .map_err(|e| e.to_string())?;
                runs.push(r);
            }
            Err(e) => println!("mesh {n}x{n}: FAILED: {e}"),
        }
    }
    bar.finish_and_clear();
    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |r| format!("{r:.4}"));
    println!("\nrho at load factor (F1/{full} N):\n");
    println!("| model | 0.05 | 0.1 | 0.15 | 0.5 | 1.0 | crease angles at 1.0 [deg] | increments | Newton its | snaps | max residual/bound | wall [s] |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    // Up to four creases each; a sheet's many as their range.
    let row_theta = |p: &miura::PathPoint| {
        let th = &p.outputs.theta;
        if th.len() > 4 {
            let lo = th.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = th.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            return format!(
                "{:.2} to {:.2} ({} creases)",
                lo.to_degrees(),
                hi.to_degrees(),
                th.len()
            );
        }
        th.iter()
            .map(|t| format!("{:.2}", t.to_degrees()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let cells: Vec<String> = factors.iter().map(|&lf| fmt(at(&rigid, lf))).collect();
    println!(
        "| rigid | {} | {} | - | - | - | - | - |",
        cells.join(" | "),
        row_theta(rigid.last().unwrap())
    );
    for r in &runs {
        let cells: Vec<String> = factors.iter().map(|&lf| fmt(at(&r.steps, lf))).collect();
        let worst = r.points.iter().map(|p| p.residual).fold(0.0, f64::max);
        println!(
            "| flexible {n}x{n} | {} | {} | {} | {} | {} | {worst:.1e} | {:.1} |",
            cells.join(" | "),
            row_theta(r.steps.last().unwrap()),
            r.points.len() - 1,
            r.iterations,
            r.snaps,
            r.seconds,
            n = r.n
        );
    }
    println!("\nform-found initial state e0f:\n");
    println!("| mesh | Newton its | residual | crease angles [deg] | rho | sigma_vm,max [MPa] | element (facet, i, j) |");
    println!("|---|---|---|---|---|---|---|");
    for r in &runs {
        let p = &r.points[0];
        println!(
            "| {n}x{n} | {} | {:.2e} | {} | {:.5} | {:.3} | {:?} |",
            r.form_finding.0,
            r.form_finding.1,
            row_theta(p),
            p.outputs.rho,
            r.vm_max.0 / 1e6,
            r.vm_max.1,
            n = r.n
        );
    }
    if let Some(fine) = runs.last() {
        println!(
            "\ndifference of rho to the finest mesh ({0}x{0}):\n",
            fine.n
        );
        println!("| mesh | 0.05 | 0.1 | 0.15 | 0.5 | 1.0 | max over the load steps | max |dtheta| at 1.0 [deg] |");
        println!("|---|---|---|---|---|---|---|---|");
        for r in &runs[..runs.len() - 1] {
            let cells: Vec<String> = factors
                .iter()
                .map(|&lf| match (at(&r.steps, lf), at(&fine.steps, lf)) {
                    (Some(a), Some(b)) => format!("{:+.4}", a - b),
                    _ => "-".into(),
                })
                .collect();
            let worst = r
                .steps
                .iter()
                .zip(&fine.steps)
                .map(|(a, b)| (a.outputs.rho - b.outputs.rho).abs())
                .fold(0.0, f64::max);
            let (ta, tb) = (
                &r.steps.last().unwrap().outputs.theta,
                &fine.steps.last().unwrap().outputs.theta,
            );
            let dth = ta
                .iter()
                .zip(tb)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            println!(
                "| {n}x{n} | {} | {worst:.4} | {:.2} |",
                cells.join(" | "),
                dth.to_degrees(),
                n = r.n
            );
        }
    }
    Ok(())
}

fn run_static(path: &Path) -> Result<(), Failure> {
    let sc = membrane::scene::plate::PlateScene::from_file(path).map_err(|e| e.to_string())?;
    eprintln!("lambda,iterations,residual");
    let (model, x, report) = membrane::simulation::plate::solve_plate_scene(&sc, |rec, _| {
        eprintln!("{:.6},{},{:.3e}", rec.lambda, rec.iterations, rec.residual)
    })
    .map_err(Failure::Solver)?;
    eprintln!(
        "{} steps, {} cuts, strain energy {:e} J",
        report.steps.len(),
        report.cuts,
        model.strain_energy(&x)
    );
    print!("{}", model.positions_csv(&x));
    Ok(())
}

/// Writes the von Mises field at time `t` to `dir/vm_t<t>.csv` and prints its peak to stderr.
fn write_stress_field(model: &dyn Model, t: f64, dir: &Path) -> Result<(), String> {
    let field = model.stress_field();
    if field.is_empty() {
        return Err("--stress-at needs a flexible model".into());
    }
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let mut csv = String::from(
        "facet,element,x_m,y_m,z_m,x0_m,y0_m,z0_m,sigma_vm_Pa,nearest_point,distance_m\n",
    );
    for s in &field {
        csv += &format!(
            "{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{:e}\n",
            s.facet,
            s.element,
            s.current.x,
            s.current.y,
            s.current.z,
            s.reference.x,
            s.reference.y,
            s.reference.z,
            s.sigma_vm,
            s.nearest.0,
            s.nearest.1
        );
    }
    let path = dir.join(format!("vm_t{t}.csv"));
    std::fs::write(&path, csv).map_err(|e| format!("{}: {e}", path.display()))?;
    let peak = field
        .iter()
        .max_by(|a, b| a.sigma_vm.total_cmp(&b.sigma_vm))
        .expect("not empty");
    let mut sorted: Vec<f64> = field.iter().map(|s| s.sigma_vm).collect();
    sorted.sort_by(f64::total_cmp);
    eprintln!(
        "t = {t} s: sigma_vm max {:.1} MPa (median over elements {:.2} MPa) in facet {} element {}, {:.2} mm from point {} (reference); field in {}",
        peak.sigma_vm / 1e6,
        sorted[sorted.len() / 2] / 1e6,
        peak.facet,
        peak.element,
        peak.nearest.1 * 1e3,
        peak.nearest.0,
        path.display()
    );
    Ok(())
}

/// A plate scene (facets, supports, loads) rather than a deployment scene: it has `facets`.
fn is_plate_scene(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| t.contains_key("facets"))
}

/// `membrane run PLATE_SCENE --mode dynamic`: the plate from rest under its loads (held) and
/// gravity; CSV of the facet corners and the energies every `step` seconds to stdout, the
/// integrator's work to stderr.
fn run_plate_dynamic(
    path: &Path,
    time: f64,
    step: f64,
    tolerance: Option<f64>,
    spectral_radius: Option<f64>,
    fixed_step: Option<f64>,
) -> Result<(), Failure> {
    use membrane::scene::plate::PlateScene;
    let mut sc = PlateScene::from_file(path).map_err(|e| e.to_string())?;
    if let Some(t) = tolerance {
        sc.dynamics.integrator_tolerance = t;
    }
    if let Some(r) = spectral_radius {
        sc.dynamics.spectral_radius = r;
    }
    if let Some(h) = fixed_step {
        sc.dynamics.fixed_step = h;
    }
    let problem = sc.to_problem().map_err(|e| e.to_string())?;
    let mut head = vec!["t".to_string()];
    for f in 0..problem.facets.len() {
        for c in 0..4 {
            for x in ["x", "y", "z"] {
                head.push(format!("f{f}c{c}_{x}"));
            }
        }
    }
    head.extend(["W_ext", "E_strain", "E_kinetic"].map(String::from));
    println!("{}", head.join(","));
    let clock = std::time::Instant::now();
    let (model, integ, st) = membrane::simulation::plate::integrate_plate(
        &problem,
        sc.dynamics.gravity(),
        sc.size(),
        sc.dynamics.options(),
        time,
        step,
        |s| {
            let m = &s.model.mesh;
            let mut row = vec![format!("{:.6}", s.t)];
            for (f, facet) in m.facets.iter().enumerate() {
                for c in 0..4 {
                    let r = s
                        .model
                        .node_position(&s.state.q, m.global_node(f, facet.corner_node(c)));
                    row.extend(r.iter().map(|x| format!("{x:.9e}")));
                }
            }
            row.push(format!("{:.9e}", s.state.w_ext));
            row.push(format!("{:.9e}", s.model.strain_energy(&s.state.q)));
            row.push(format!("{:.9e}", s.integrator.kinetic_energy(&s.state.v)));
            println!("{}", row.join(","));
        },
    )
    .map_err(Failure::Solver)?;
    let (c, k) = (integ.counters, integ.steps);
    let e_num = st.w_ext - model.strain_energy(&st.q) - integ.kinetic_energy(&st.v) - st.e_damping;
    eprintln!(
        "{} steps ({} rejected), {} Newton iterations, {} tangents, {} factorizations; \
         W_ext {:.6e} J, E_damping {:.3e} J, E_num {:.3e} J; {:.2} s wall",
        k.steps,
        k.rejected,
        k.iterations,
        c.tangents,
        c.factorizations,
        st.w_ext,
        st.e_damping,
        e_num,
        clock.elapsed().as_secs_f64()
    );
    Ok(())
}

fn hard_cases(filter: Option<&str>) -> Result<(), String> {
    use membrane::verify::hard;
    println!("| case | family | expected | outcome | what happened | Newton its | wall [s] |");
    println!("|---|---|---|---|---|---|---|");
    let mut failed = Vec::new();
    for c in hard::cases() {
        if filter.is_some_and(|f| !c.name.contains(f)) {
            continue;
        }
        let o = hard::run_case(&c);
        println!(
            "| `{}` | {} | {} | {} | {} | {} | {:.2} |",
            c.name,
            c.family,
            c.expected,
            if o.passed { "pass" } else { "FAIL" },
            o.detail,
            o.iterations,
            o.seconds
        );
        if !o.passed {
            failed.push(c.name);
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("hard cases failed: {}", failed.join(", ")))
    }
}

/// Exit status 0 on success, 1 where a solve did not converge, found no stable equilibrium or a
/// check failed, 2 for bad input or usage.
fn main() -> ExitCode {
    // A closed pipe (`membrane run … | head`) ends the process quietly, as it does other tools,
    // instead of a panic on the next line written.
    // SAFETY: called first, before any other thread exists; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Solver(e)) => {
            eprintln!("membrane: {e}");
            ExitCode::from(1)
        }
        Err(Failure::Input(e)) => {
            eprintln!("membrane: {e}");
            ExitCode::from(2)
        }
    }
}

/// (t, value) rows of the first two columns of a CSV with a header line.
fn read_history(path: &Path) -> Result<Vec<(f64, f64)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let mut cols = line.split(',').map(|c| c.trim().parse::<f64>());
        match (cols.next(), cols.next()) {
            (Some(Ok(t)), Some(Ok(v))) if t.is_finite() && v.is_finite() => rows.push((t, v)),
            _ => {
                return Err(format!(
                    "{}: line {}: expected t,value",
                    path.display(),
                    i + 1
                ))
            }
        }
    }
    if rows.len() < 2 || rows.windows(2).any(|w| w[1].0 <= w[0].0) {
        return Err(format!(
            "{}: need at least two rows with increasing t",
            path.display()
        ));
    }
    Ok(rows)
}

/// Linear interpolation in a history, held constant beyond its ends.
fn interpolate(h: &[(f64, f64)], t: f64) -> f64 {
    if t <= h[0].0 {
        return h[0].1;
    }
    for w in h.windows(2) {
        if t <= w[1].0 {
            let (a, b) = (w[0], w[1]);
            return a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0);
        }
    }
    h[h.len() - 1].1
}
