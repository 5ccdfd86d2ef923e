//! Result files: `solution.json`, `timeseries.csv`, SVG plots and `report.md`, written
//! atomically (to a temporary file in the same folder, then renamed), so a
//! crash never leaves a half-written result.

pub mod markdown;
pub mod plot;

use crate::driver::SolutionFile;
use crate::ocp::solution::PhaseHistory;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// The time series of every phase as CSV: one row per node, columns
/// `phase,time,<states>,<controls>,<algebraics>,<outputs>` (units in the header).
pub fn timeseries_csv(phases: &[PhaseHistory]) -> String {
    let mut out = String::new();
    for (p, h) in phases.iter().enumerate() {
        let cols: Vec<_> = h
            .states
            .iter()
            .chain(&h.controls)
            .chain(&h.algebraics)
            .chain(&h.outputs)
            .collect();
        if p == 0 || phases.len() > 1 {
            out.push_str("phase,time [s]");
            for c in &cols {
                out.push_str(&format!(",{} [{}]", c.name, c.unit));
            }
            out.push('\n');
        }
        for (k, t) in h.time.iter().enumerate() {
            out.push_str(&format!("{},{}", h.name, t));
            for c in &cols {
                out.push_str(&format!(",{}", c.values[k]));
            }
            out.push('\n');
        }
    }
    out
}

/// Writes `solution.json`, `timeseries.csv` and one SVG per phase (states
/// and controls against time) into `dir`; returns the files written.
pub fn write_results(dir: &Path, file: &SolutionFile) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = vec![];
    let json = serde_json::to_string_pretty(file).map_err(std::io::Error::other)?;
    let p = dir.join("solution.json");
    write_atomic(&p, json.as_bytes())?;
    written.push(p);
    let phases: Vec<PhaseHistory> = file.phases.iter().map(|p| p.history.clone()).collect();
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

/// Reads a `solution.json` written by [`write_results`].
pub fn read_solution(path: &Path) -> Result<SolutionFile, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text)
        .map_err(|e| format!("{} is not a solution file of mdl: {e}", path.display()))
}
