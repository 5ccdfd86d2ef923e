//! `mdl simulate`: re-integrate a solution's ODE with its optimal controls
//! and compare with the collocated states.

use super::AppError;
use crate::driver::{self, SolveOptions};
use crate::ir::Model;
use crate::results::{SimReport, SolutionFile};
use std::path::{Path, PathBuf};

/// Re-integrates the phases of a solution file of `model` (see
/// [`crate::driver::simulate`]). The model is transcribed on the solution's
/// grid so the exact control polynomials are used.
pub fn simulate(
    model: &Model,
    sol: &SolutionFile,
    rtol: f64,
    stiff: bool,
) -> Result<SimReport, AppError> {
    let tr = crate::ocp::transcribe::transcribe(model, &driver::grid_of(sol))?;
    let n = tr.nlp.reduction().free_index.len();
    if sol.variables.len() != n {
        return Err(AppError::GridMismatch {
            variables: sol.variables.len(),
            transcribed: n,
        });
    }
    Ok(driver::simulate::simulate(
        &tr,
        model,
        &sol.variables,
        rtol,
        stiff,
    )?)
}

/// Solves `model` without any output, for a simulation that was given no
/// solution file.
pub fn solve_silently(model: &Model) -> Result<SolutionFile, AppError> {
    let mut opts = SolveOptions::default();
    opts.settings.print_level = crate::solve::PrintLevel::Silent;
    Ok(driver::solve_model(model, &opts)?.file)
}

/// Writes `simulation.csv` and the comparison plots into `dir`.
pub fn write_simulation(report: &SimReport, dir: &Path) -> Result<Vec<PathBuf>, AppError> {
    crate::report::write_simulation(dir, report).map_err(|source| AppError::WriteTo {
        dir: dir.to_path_buf(),
        source,
    })
}
