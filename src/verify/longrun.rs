//! Long runs through the FMU layer (an in-process [`Instance`], as a host drives it): the
//! Miura-ori unit under a stationary load cycle, F1 = full·(c + a·sin(2πk/P)) at step k, between
//! two loads with no snap between them. Printed per run: resident memory and time per step over
//! the first and the last window of steps (both must stay flat), and the drift of ρ from one
//! cycle to the next (the law is elastic: the same load gives the same state).

use crate::fmi::instance::{Instance, Status};
use crate::fmi::model_description::guid;
use crate::fmi::variables::{table, Value};
use crate::scene::Scene;
use std::path::Path;
use std::time::Instant;

/// One long run.
#[derive(Clone, Debug)]
pub struct LongRunRow {
    pub name: String,
    pub steps: usize,
    /// Load cycle: (lower, upper) load factor and period in steps.
    pub cycle: (f64, f64, usize),
    /// Mean wall time per step over the first and the last window (s).
    pub step_time: (f64, f64),
    /// Resident set size after the first and after the last window (bytes).
    pub rss: (u64, u64),
    /// Largest |ρ(k) − ρ(k − P)| over the run.
    pub drift: f64,
    pub window: usize,
}

/// Resident set size of this process (bytes), from /proc/self/statm; 0 where there is none.
pub fn resident_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<u64>().ok())
        .map_or(0, |pages| pages * 4096)
}

/// Runs `steps` quasi-static communication steps of 10 ms on the scene file `scene_file` (its
/// crease law beside it), with parameters `params` set before initialization.
pub fn long_run(
    name: &str,
    scene_file: &Path,
    params: &[(&str, Value)],
    steps: usize,
    cycle: (f64, f64, usize),
) -> Result<LongRunRow, String> {
    let dir = std::env::temp_dir().join(format!("membrane-longrun-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let text = std::fs::read_to_string(scene_file).map_err(|e| e.to_string())?;
    let scene = Scene::from_toml_str(&text).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("scene.toml"), &text).map_err(|e| e.to_string())?;
    let law = scene.crease_law_path(scene_file.parent().unwrap_or(Path::new(".")));
    std::fs::copy(&law, dir.join(&scene.crease_law.file)).map_err(|e| e.to_string())?;
    let mut inst = Instance::new(name, &guid(&scene), &dir, Box::new(|_, _, _| {}), false)?;
    let vars = table(&scene);
    let vr = |n: &str| {
        vars.iter()
            .find(|v| v.name == n)
            .map(|v| v.vr)
            .ok_or_else(|| format!("no variable {n}"))
    };
    for (n, v) in params {
        inst.set(&[vr(n)?], std::slice::from_ref(v))?;
    }
    inst.setup_experiment(0.0);
    inst.enter_initialization_mode();
    if inst.exit_initialization_mode() != Status::Ok {
        return Err(format!("{name}: initialization failed"));
    }
    let (input, rho) = (vr(&scene.actuators[0].name)?, vr("rho")?);
    let full = scene.actuators[0].full_load;
    let (lo, hi, period) = cycle;
    let window = (steps / 10).clamp(1, 1000);
    if steps < 2 * window + period {
        return Err(format!(
            "{name}: {steps} steps are too few for two windows after a cycle"
        ));
    }
    // ρ of the last cycle (a ring): the drift is measured on line, so that the bench's own memory
    // stays flat too.
    let mut ring = vec![f64::NAN; period];
    let mut drift: f64 = 0.0;
    let (mut t_first, mut rss_first) = (0.0, 0);
    let h = 0.01;
    let mut clock = Instant::now();
    for k in 0..steps {
        let phase = 2.0 * std::f64::consts::PI * k as f64 / period as f64;
        let f = full * (0.5 * (lo + hi) + 0.5 * (hi - lo) * phase.sin());
        inst.set(&[input], &[Value::Real(f)])?;
        let s = inst.do_step(k as f64 * h, h);
        if s != Status::Ok {
            return Err(format!("{name}: step {k} at F = {f} returned {s:?}"));
        }
        match inst.get(&[rho], crate::fmi::variables::VarType::Real)?[0] {
            Value::Real(x) => {
                if k >= period {
                    drift = drift.max((x - ring[k % period]).abs());
                }
                ring[k % period] = x;
            }
            _ => return Err("rho is not real".into()),
        }
        // The first window starts after one whole cycle (the first step goes from rest to the
        // middle of the cycle at once).
        if k + 1 == period {
            clock = Instant::now();
        }
        if k + 1 == period + window {
            t_first = clock.elapsed().as_secs_f64() / window as f64;
            rss_first = resident_bytes();
        }
        if k + 1 == steps - window {
            clock = Instant::now();
        }
    }
    let t_last = clock.elapsed().as_secs_f64() / window as f64;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(LongRunRow {
        name: name.into(),
        steps,
        cycle,
        step_time: (t_first, t_last),
        rss: (rss_first, resident_bytes()),
        drift,
        window,
    })
}

/// The benchmark rows: 10⁵ rigid steps and 10⁴ steps of the flexible 2×2 unit (`scale` divides
/// both, for a quick look).
pub fn print_long_runs(scenes: &Path, scale: usize) -> Result<(), String> {
    let miura = scenes.join("miura.toml");
    let scale = scale.max(1);
    println!("| run | steps | load cycle (× full load, period) | time per step, first / last window [ms] | ratio | RSS after first / last window [MiB] | growth [KiB] | ρ drift per cycle |");
    println!("|---|---|---|---|---|---|---|---|");
    let rows = [
        long_run("rigid", &miura, &[], 100_000 / scale, (0.2, 0.8, 100))?,
        long_run(
            "flexible_2x2",
            &miura,
            &[("fidelity", Value::Integer(2)), ("mesh", Value::Integer(2))],
            10_000 / scale,
            (0.6, 0.8, 100),
        )?,
    ];
    for r in &rows {
        println!(
            "| {} | {} | {}–{}, {} steps | {:.4} / {:.4} (windows of {}) | {:.2} | {:.1} / {:.1} | {:+.0} | {:.1e} |",
            r.name,
            r.steps,
            r.cycle.0,
            r.cycle.1,
            r.cycle.2,
            1e3 * r.step_time.0,
            1e3 * r.step_time.1,
            r.window,
            r.step_time.1 / r.step_time.0,
            r.rss.0 as f64 / 1048576.0,
            r.rss.1 as f64 / 1048576.0,
            (r.rss.1 as f64 - r.rss.0 as f64) / 1024.0,
            r.drift
        );
    }
    println!("\nquasi-static steps of 10 ms through fmi::instance (the FMU layer, in process); release, one core.");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A short cycle on the rigid unit: every step succeeds, the same load gives the same ρ
    /// (elastic law, no drift), and the figures are measured.
    #[test]
    fn a_short_rigid_load_cycle_does_not_drift() {
        let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("fmu/scenes/miura.toml");
        let r = long_run("test", &scenes, &[], 500, (0.2, 0.8, 50)).unwrap();
        assert!(r.drift < 1e-9, "drift {}", r.drift);
        assert!(r.step_time.0 > 0.0 && r.step_time.1 > 0.0);
        assert!(r.rss.0 > 0, "no /proc/self/statm");
    }
}
