//! Result folders: `solution.json`, `timeseries.csv`, SVG plots and
//! `report.md` of a solve, and the files of a re-integration. The data and the
//! atomic writing are `crate::results`; this module adds the figures and the
//! markdown.

pub mod markdown;
pub mod plot;

use crate::results::{timeseries_csv, write_atomic, write_solution, SimReport, SolutionFile};
use std::path::{Path, PathBuf};

/// Writes `solution.json`, `timeseries.csv` and one SVG per phase (states
/// and controls against time) into `dir`; returns the files written.
pub fn write_results(dir: &Path, file: &SolutionFile) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = vec![];
    let p = dir.join("solution.json");
    write_solution(&p, file)?;
    written.push(p);
    let phases = file.histories();
    let p = dir.join("timeseries.csv");
    write_atomic(&p, timeseries_csv(&phases).as_bytes())?;
    written.push(p);
    for h in &phases {
        let svg = plot::phase_plot(h);
        let p = dir.join(format!("{}.svg", h.name));
        write_atomic(&p, svg.as_bytes())?;
        written.push(p);
    }
    // Last, so that it lists every figure in the folder (also those other
    // commands wrote there, e.g. a planform or a PTMS graph).
    let p = dir.join("report.md");
    write_atomic(&p, markdown::study_report(file, dir).as_bytes())?;
    written.push(p);
    Ok(written)
}

/// Writes `simulation.csv` and one comparison SVG per phase into `dir`;
/// returns the files written.
pub fn write_simulation(dir: &Path, report: &SimReport) -> std::io::Result<Vec<PathBuf>> {
    let mut out = vec![];
    let path = dir.join("simulation.csv");
    write_atomic(&path, report.csv().as_bytes())?;
    out.push(path);
    for p in &report.phases {
        let svg = plot::comparison_plot(p);
        let path = dir.join(format!("{}_simulation.svg", p.phase));
        write_atomic(&path, svg.as_bytes())?;
        out.push(path);
    }
    Ok(out)
}
