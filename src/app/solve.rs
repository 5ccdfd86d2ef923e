//! `mdl solve`: solve a model and write its result folder.

use super::AppError;
use crate::driver::{self, SolveOptions};
use crate::ir::Model;
use crate::results::{ResultDir, SolutionFile};
use std::path::{Path, PathBuf};

/// A solve whose result folder was written.
pub struct Written {
    pub file: SolutionFile,
    /// Whether the solver's status is a success.
    pub success: bool,
    /// The files written, in the order written.
    pub paths: Vec<PathBuf>,
}

/// Solves `model` and writes `solution.json`, `timeseries.csv`, the plots and
/// `report.md` into `out`, as a whole (see [`ResultDir`]). The folder is
/// locked and checked before the solve starts, so an unwritable or busy
/// `out` is reported at once.
pub fn solve_and_write(
    model: &Model,
    opts: &SolveOptions,
    out: &Path,
) -> Result<Written, AppError> {
    let dir = ResultDir::prepare(out)?;
    let outcome = driver::solve_model(model, opts)?;
    let paths = crate::report::write_results_into(dir, &outcome.file).map_err(|source| {
        AppError::WriteResults {
            dir: out.to_path_buf(),
            source,
        }
    })?;
    Ok(Written {
        file: outcome.file,
        success: outcome.solution.status.is_success(),
        paths,
    })
}
