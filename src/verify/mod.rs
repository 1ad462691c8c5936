//! Verification benchmarks: each case returns [`CaseResult`] rows.
//!
//! * [`kirchhoff`]: linear square plate under pressure (SS / clamped).
//! * [`strip`]: Sze, Liu & Lo (2004) cantilever strip under end shear.
//! * [`skew`]: parallelogram patch tests, Morley's skew plate, rotated strip.
//! * [`vibration`]: cantilever square plate frequencies.
//! * [`falling_plate`]: the Dufva–Shabana falling plate pendulum against Exudyn.
//! * [`bench`]: timing table.
//! * [`longrun`]: long runs through the FMU layer (memory and time per step, start and end).

pub mod bench;
pub mod crease;
pub mod falling_plate;
pub mod hard;
pub mod kirchhoff;
pub mod longrun;
pub mod miura;
pub mod skew;
pub mod strip;
pub mod vibration;
pub mod zfold;
pub mod zfold_strip;

/// One printed row of a benchmark.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// Case name.
    pub case: String,
    /// Reference value.
    pub reference: f64,
    /// Computed value.
    pub result: f64,
    /// Relative error `(result − reference)/|reference|` (or the case's own metric, see its docs).
    pub error: f64,
    /// Tolerance on `|error|`.
    pub tolerance: f64,
    /// Whether `|error| ≤ tolerance`.
    pub pass: bool,
    /// Mesh description.
    pub mesh: String,
    /// Wall time (s).
    pub seconds: f64,
}

impl CaseResult {
    /// Row with relative error against `reference`.
    pub fn relative(
        case: &str,
        reference: f64,
        result: f64,
        tolerance: f64,
        mesh: &str,
        seconds: f64,
    ) -> CaseResult {
        let error = (result - reference) / reference.abs();
        CaseResult::with_error(case, reference, result, error, tolerance, mesh, seconds)
    }

    /// Row with a case-specific error metric.
    pub fn with_error(
        case: &str,
        reference: f64,
        result: f64,
        error: f64,
        tolerance: f64,
        mesh: &str,
        seconds: f64,
    ) -> CaseResult {
        CaseResult {
            case: case.to_string(),
            reference,
            result,
            error,
            tolerance,
            pass: error.abs() <= tolerance,
            mesh: mesh.to_string(),
            seconds,
        }
    }

    /// Table header matching [`Self::row`].
    pub fn header() -> String {
        format!(
            "{:<34} {:>13} {:>13} {:>11} {:>9} {:>5} {:<16} {:>8}",
            "case", "reference", "result", "error", "tol", "pass", "mesh", "time[s]"
        )
    }

    /// One formatted table row.
    pub fn row(&self) -> String {
        format!(
            "{:<34} {:>13.6e} {:>13.6e} {:>11.3e} {:>9.1e} {:>5} {:<16} {:>8.3}",
            self.case,
            self.reference,
            self.result,
            self.error,
            self.tolerance,
            if self.pass { "ok" } else { "FAIL" },
            self.mesh,
            self.seconds
        )
    }
}

/// Prints rows as a table.
pub fn print_table(rows: &[CaseResult]) {
    println!("{}", CaseResult::header());
    for r in rows {
        println!("{}", r.row());
    }
}
