//! Result folders: `solution.json`, `timeseries.csv`, SVG plots and
//! `report.md` of a solve, and the files of a re-integration. The data and the
//! atomic writing are `crate::results`; this module adds the figures and the
//! markdown; a solve's folder is written as a whole (`results::ResultDir`).

pub mod markdown;
pub mod plot;
pub mod trade;

use crate::results::{
    timeseries_csv, write_atomic, write_synced, ResultDir, SimReport, SolutionFile,
};
use std::path::{Path, PathBuf};

/// [`write_results_into`] a folder prepared at `dir`.
pub fn write_results(dir: &Path, file: &SolutionFile) -> std::io::Result<Vec<PathBuf>> {
    let dir = ResultDir::prepare(dir).map_err(std::io::Error::other)?;
    write_results_into(dir, file)
}

/// Writes `solution.json`, `timeseries.csv`, one SVG per phase (states and
/// controls against time) and `report.md` into the staging folder of `dir`,
/// carries over what other commands wrote there, and swaps the whole folder
/// into place; returns the files written (at their final paths).
pub fn write_results_into(dir: ResultDir, file: &SolutionFile) -> std::io::Result<Vec<PathBuf>> {
    let stage = dir.path().to_path_buf();
    let mut written = vec![];
    let json = serde_json::to_string_pretty(file).map_err(std::io::Error::other)?;
    let p = stage.join("solution.json");
    write_synced(&p, json.as_bytes())?;
    written.push(p);
    let phases = file.histories();
    let p = stage.join("timeseries.csv");
    write_synced(&p, timeseries_csv(&phases).as_bytes())?;
    written.push(p);
    for h in &phases {
        let svg = plot::phase_plot(h);
        let p = stage.join(format!("{}.svg", h.name));
        write_synced(&p, svg.as_bytes())?;
        written.push(p);
    }
    if file.refinement.is_some() {
        for (h, mesh) in phases.iter().zip(&file.mesh_error) {
            let p = stage.join(format!("{}_mesh.svg", h.name));
            write_synced(&p, plot::mesh_plot(h, mesh).as_bytes())?;
            written.push(p);
        }
    }
    dir.carry_over()?;
    // Last, so that it lists every figure in the folder (also those other
    // commands wrote there, e.g. a planform or a PTMS graph).
    let p = stage.join("report.md");
    write_synced(&p, markdown::study_report(file, &stage).as_bytes())?;
    written.push(p);
    dir.commit(&written)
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
