//! Result files on disk: every file is written atomically (to a temporary
//! file in the same folder, then renamed), so a crash never leaves a
//! half-written result; `solution.json` is read back as a [`SolutionFile`].

use super::SolutionFile;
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
/// `phase,time,<states>,<controls>,<algebraics>,<outputs>`, each value in the
/// unit the model declared for it, written in the header (`h [ft]`,
/// `der(h) [ft/s]`). `solution.json` holds the same values in SI.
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
            out.push_str(&format!("phase,time [{}]", h.time_display.unit));
            for c in &cols {
                out.push_str(&format!(",{} [{}]", c.name, c.display.unit));
            }
            out.push('\n');
        }
        for (k, t) in h.time.iter().enumerate() {
            out.push_str(&format!("{},{}", h.name, cell(h.time_display.show(*t))));
            for c in &cols {
                out.push_str(&format!(",{}", cell(c.display.show(c.values[k]))));
            }
            out.push('\n');
        }
    }
    out
}

/// A number for a CSV cell: rounded to 15 significant digits, so that a
/// value converted from SI reads as it was declared (`260000` ft, not the
/// `259999.99999999994` of the division by 0.3048), in its shortest form.
pub fn cell(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let rounded: f64 = format!("{v:.14e}").parse().unwrap_or(v);
    rounded.to_string()
}

/// Why a `solution.json` could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read {}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{} is not a solution file of mdl: {source}", path.display())]
    Format {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{} holds a value that is not finite ({what}): it cannot seed a solve", path.display())]
    NonFinite { path: PathBuf, what: String },
}

/// Writes `file` as pretty-printed JSON to `path` atomically.
pub fn write_solution(path: &Path, file: &SolutionFile) -> std::io::Result<()> {
    let json = serde_json::to_string_pretty(file).map_err(std::io::Error::other)?;
    write_atomic(path, json.as_bytes())
}

/// Reads a `solution.json` written by [`write_solution`]. JSON has no NaN
/// or infinity, so the values of a failed solve that were not finite are
/// written as `null`; they read back as NaN.
pub fn read_solution(path: &Path) -> Result<SolutionFile, ReadError> {
    let text = std::fs::read_to_string(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let format = |source| ReadError::Format {
        path: path.to_path_buf(),
        source,
    };
    let first = match serde_json::from_str::<SolutionFile>(&text) {
        Ok(mut file) => {
            file.fill_display_units();
            return Ok(file);
        }
        Err(e) => e,
    };
    let Ok(mut value) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Err(format(first));
    };
    nulls_to_marker(&mut value);
    let mut file: SolutionFile = serde_json::from_value(value).map_err(|_| format(first))?;
    file.restore_non_finite(NOT_FINITE);
    file.fill_display_units();
    Ok(file)
}

/// Reads a `solution.json` to start a solve from (`--init`): besides
/// [`read_solution`], the variables and the design it seeds with must be
/// finite.
pub fn read_init(path: &Path) -> Result<SolutionFile, ReadError> {
    let file = read_solution(path)?;
    if let Some(what) = file.first_non_finite_seed() {
        return Err(ReadError::NonFinite {
            path: path.to_path_buf(),
            what,
        });
    }
    Ok(file)
}

/// The number a `null` of a solution file stands for while it is read: no
/// solve writes the largest double, so it marks the values that were not
/// finite until [`SolutionFile::restore_non_finite`] turns them into NaN.
const NOT_FINITE: f64 = f64::MAX;

/// Replaces every `null` but those of the optional texts (`message`,
/// `phase`) by [`NOT_FINITE`].
fn nulls_to_marker(v: &mut serde_json::Value) {
    use serde_json::Value;
    let mut stack = vec![v];
    while let Some(v) = stack.pop() {
        match v {
            Value::Null => *v = Value::from(NOT_FINITE),
            Value::Array(a) => stack.extend(a.iter_mut()),
            Value::Object(o) => stack.extend(
                o.iter_mut()
                    .filter(|(k, _)| k.as_str() != "message" && k.as_str() != "phase")
                    .map(|(_, v)| v),
            ),
            _ => {}
        }
    }
}
